<!-- Keyboard teleop in this terminal (scripts/teleop.py): w/a/s/d or arrows, space stops, q quits.
       roslaunch visual_servoing_tesse parking.launch controller:=false    # terminal 1
       roslaunch visual_servoing_tesse teleop.launch                       # terminal 2
     Works with sim:=builtin and sim:=tesse alike (it only publishes drive_topic, /tesse/drive).
     It pauses (publishes nothing) while /parking_controller or its /drive_watchdog publishes
     the drive topic, so
     roslaunch visual_servoing_tesse parking_controller.launch takes over without a fight. -->
<launch>
  <!-- "" (unset) = the default, declared once: visual_servoing_tesse/teleop.py TeleopParams -->
  <arg name="speed_step" default=""/>        <!-- [m/s] per key press -->
  <arg name="steer_step" default=""/>        <!-- [rad] per key press -->
  <arg name="max_speed" default=""/>         <!-- [m/s] -->
  <arg name="rate" default=""/>              <!-- [Hz] command rate -->
  <arg name="launch_prefix" default=""/>     <!-- e.g. "xterm -e" for a window of its own -->
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/teleop.launch', numbers=dict(speed_step='m/s', steer_step='rad', max_speed='m/s', rate='Hz'), positive=('speed_step', 'steer_step', 'max_speed', 'rate'))) or True)"/>
  <node pkg="visual_servoing_tesse" type="teleop.py" name="teleop" output="screen"
        launch-prefix="$(arg launch_prefix)">
    <!-- drive_topic: the course's key, as the controller and the simulator read it -->
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <param if="$(eval speed_step != '')" name="speed_step" value="$(arg speed_step)"/>
    <param if="$(eval steer_step != '')" name="steer_step" value="$(arg steer_step)"/>
    <param if="$(eval max_speed != '')" name="max_speed" value="$(arg max_speed)"/>
    <param if="$(eval rate != '')" name="rate" value="$(arg rate)"/>
    <rosparam param="yield_to">[/parking_controller, /drive_watchdog]</rosparam>
  </node>
</launch>
