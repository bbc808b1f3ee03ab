<!-- The controller alone, for later: start it once you have driven the car where you want it.
       roslaunch visual_servoing_tesse parking.launch controller:=false       # sim + perception
       roslaunch visual_servoing_tesse teleop.launch                          # drive around
       roslaunch visual_servoing_tesse parking_controller.launch              # then park
       roslaunch visual_servoing_tesse parking_controller.launch mode:=line_follow speed:=2
     (for line following start line_follower.launch controller:=false: its line_finder and
     homography_node get the lookahead of that speed). parking.launch and line_follower.launch
     include this file when controller:=true (their default). The teleop pauses while the
     controller's drive_watchdog publishes /tesse/drive, and the dashboard's start/stop button
     starts this file. -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="mode" default="parking"/>       <!-- parking | line_follow -->
  <arg name="max_speed" default=""/>         <!-- [m/s] parking: "" = params/parking.yaml's -->
  <arg name="speed" default="2.0"/>          <!-- [m/s] line_follow: the line speed -->
  <arg name="drive_topic" default=""/>       <!-- "" = params_tesse.yaml's drive_topic (or
       racecar.yaml's with racecar:=true) -->
  <!-- the camera file (camera_topics: whose image topic the controller watches when no
       perception heartbeat exists, e.g. a student's detector; parking.launch passes its own) -->
  <arg name="camera_file" default="$(find visual_servoing_tesse)/params/camera_seg.yaml"/>
  <arg name="racecar" default="false"/>      <!-- true: params/racecar.yaml's drive_topic (the
       real racecar's ackermann_cmd_mux input; camera:=zed sets it) -->
  <!-- a gains overlay (flat controller keys, loaded over parking.yaml and line_follower.yaml;
       scripts/tune.py writes results/tune/best_parking.yaml, docs/tuning.md); a relative
       path is taken from the directory roslaunch runs in. "" = none -->
  <arg name="gains_file" default=""/>
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/parking_controller.launch', choices=dict(mode=('parking', 'line_follow')), numbers=dict(max_speed='m/s', speed='m/s'), positive=('max_speed', 'speed'))) or True)"/>

  <!-- The drive watchdog (docs/safety.md): the controller publishes topics.yaml's
       controller_drive_topic, drive_watchdog forwards it to the vehicle's drive topic and
       sends zero when the commands stop (robot.yaml safety.command_hold, 0.2 s): a killed or
       frozen controller cannot leave a TESSE car driving. No param switches it off. -->
  <node pkg="visual_servoing_tesse" type="drive_watchdog.py" name="drive_watchdog"
        output="screen" respawn="true" respawn_delay="0.1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/drive_watchdog.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam if="$(arg racecar)" command="load"
              file="$(find visual_servoing_tesse)/params/racecar.yaml"/>
    <param if="$(eval drive_topic != '')" name="drive_topic" value="$(arg drive_topic)"/>
  </node>

  <!-- respawn: a controller that died (it stops the car first) comes back and starts stopped -->
  <node pkg="visual_servoing_tesse" type="parking_controller.py" name="parking_controller"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/parking.yaml"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam if="$(eval mode == 'line_follow')" command="load"
              file="$(find visual_servoing_tesse)/params/line_follower.yaml"/>
    <rosparam if="$(eval gains_file != '')" command="load" file="$(arg gains_file)"/>
    <param if="$(eval mode == 'line_follow')" name="line_speed" value="$(arg speed)"/>
    <param if="$(eval max_speed != '')" name="max_speed" value="$(arg max_speed)"/>
    <!-- a new launch starts controlling (a pause, dynparam enabled false, outlives a respawn) -->
    <param name="enabled" value="true"/>
    <rosparam if="$(arg racecar)" command="load"
              file="$(find visual_servoing_tesse)/params/racecar.yaml"/>
    <param if="$(eval drive_topic != '')" name="drive_topic" value="$(arg drive_topic)"/>
    <!-- through the watchdog: it publishes controller_drive_topic, not drive_topic -->
    <param name="drive_watchdog" value="true"/>
  </node>
</launch>
