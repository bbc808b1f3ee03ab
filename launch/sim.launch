<!-- The built-in headless TESSE stand-in (scripts/tesse_sim_node.py).
       roslaunch visual_servoing_tesse sim.launch track:=line_follower_flat
     Publishes /tesse/seg_cam/rgb/image_raw, /tesse/seg_cam/camera_info, /tesse/odom, tf,
     /clock (sim time) and /tesse_sim/ground_truth/*; listens to /tesse/drive. The RGB camera
     (/tesse/left_cam/rgb/image_raw, /tesse/left_cam/camera_info) while subscribed:
     sim_args:="rgb_camera/lighting_seed=3" (docs/rgb_camera.md).
     Included by launch/include/tesse.xml (which passes all its args, hence `sim`). -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="track" default="big_cone_parking"/>   <!-- spawn: see sim/tracks.py TRACK_NAMES -->
  <arg name="seed" default="-1"/>                  <!-- >= 0: a random start of that family -->
  <arg name="rate_factor" default="1.0"/>          <!-- sim s per wall s; 0 = flat out -->
  <arg name="encoding" default="rgb8"/>            <!-- rgb8 (TESSE) or bgr8 -->
  <arg name="csv_path" default=""/>                <!-- "" = the course's mapping at the package root when there, else params/tesse_labels.csv -->
  <arg name="use_sim_time" default="true"/>
  <arg name="rviz" default="false"/>
  <arg name="sim_args" default=""/>                <!-- extra section/key=value overrides -->
  <arg name="sim" default="builtin"/>              <!-- passed by include/tesse.xml -->
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=(dirname() + '/sim.launch', dirname() + '/include/tesse.xml'), numbers=dict(seed='an integer, -1 = the track itself', rate_factor='sim s per wall s'))) or True)"/>

  <param name="/use_sim_time" value="$(arg use_sim_time)"/>
  <param name="/track" value="$(arg track)"/>

  <node pkg="visual_servoing_tesse" type="tesse_sim_node.py" name="tesse_sim" output="screen"
        required="true" args="$(arg sim_args)">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/sim.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <param name="sim/seed" value="$(arg seed)"/>
    <param name="sim/rate_factor" value="$(arg rate_factor)"/>
    <param name="sim/csv_path" value="$(arg csv_path)"/>
    <param name="camera/encoding" value="$(arg encoding)"/>
  </node>

  <!-- rviz needs a display: without one, one line says so instead of a dying node -->
  <node if="$(eval arg('rviz') and optenv('DISPLAY', '') != '')" pkg="rviz" type="rviz"
        name="rviz" args="-d $(find visual_servoing_tesse)/rviz/tesse_sim.rviz"/>
  <node if="$(eval arg('rviz') and optenv('DISPLAY', '') == '')" pkg="visual_servoing_tesse"
        type="launch_note.py" name="rviz_note" output="screen"
        args="rviz:=true needs a display (DISPLAY is unset): rviz not started. Watch the seg camera headless with: make demo (results/demo/seg_camera.mp4)"/>
</launch>
