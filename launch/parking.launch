<!-- Module 3, everything: the TESSE side, cone_detector, homography_node, parking_controller.
       roslaunch visual_servoing_tesse parking.launch [camera:=seg|rgb|zed] [sim:=builtin|tesse|none] [track:=big_cone_parking]
                 [sim_args:="sim/seed=4 sim/rate_factor=2 camera/width=640 camera/height=360"]
                 [max_speed:=3.0] [controller:=false] [dashboard:=true]
                 [cone_detector:=false] [homography:=false]   (bring your own node: README)
     rqt_plot /parking_error/x_error /parking_error/y_error /parking_error/distance_error
     The perception nodes respawn if they die; the controller stops the car (zero speed) while
     images stop arriving (> image_timeout) and stays stopped until a cone is seen.
     Gains: params/parking.yaml, live with rosrun rqt_reconfigure rqt_reconfigure (or
     rosrun dynamic_reconfigure dynparam set /parking_controller k_speed 1.0). -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="camera" default="seg"/>       <!-- seg | rgb | zed (include/camera.xml) -->
  <arg name="camera_file" default="$(eval find('visual_servoing_tesse') + '/params/camera_' + (camera if camera in ('seg', 'rgb', 'zed') else 'seg') + '.yaml')"/>
  <arg name="sim" default="$(eval 'none' if camera == 'zed' else 'builtin')"/>
  <arg name="track" default="big_cone_parking"/>
  <arg name="scene" default="1"/>         <!-- sim:=tesse: the bridge's initial_scene (1 = Windridge City) -->
  <arg name="bridge_args" default=""/>    <!-- sim:=tesse: "client_ip=... self_ip=..." (include/tesse.xml) -->
  <arg name="sim_args" default=""/>
  <arg name="max_speed" default=""/>   <!-- [m/s] "" = params/parking.yaml's -->
  <arg name="csv_path" default=""/>   <!-- label map: "" = the course's full mapping at the package root when there (scripts/course_files.py), else params/tesse_labels.csv -->
  <!-- the controller's drive topic: "" = params_tesse.yaml's (/tesse/drive); camera:=zed:
       params/racecar.yaml's (the racecar's navigation input of its ackermann_cmd_mux) -->
  <arg name="drive_topic" default=""/>
  <arg name="gains_file" default=""/>   <!-- a gains overlay for the controller (docs/tuning.md) -->
  <arg name="cone_detector" default="true"/>   <!-- false: no cone_detector; run your own (publishing /relative_cone_px) -->
  <arg name="homography" default="true"/>   <!-- false: no homography_node; run your own (publishing /relative_cone) -->
  <arg name="controller" default="true"/>   <!-- false: sim + perception only; start the
       controller later with parking_controller.launch (drive there first with teleop.launch) -->
  <arg name="dashboard" default="false"/>   <!-- true: the browser dashboard (dashboard.launch) -->
  <arg name="dashboard_host" default="127.0.0.1"/>
  <arg name="dashboard_port" default="8080"/>
  <!-- true: record /parking_error from the start of the run (plot_errors.py, started before
       the other nodes) and write PLOT_OUT.png and .csv when the launch ends (Ctrl-C) -->
  <arg name="plot" default="false"/>
  <arg name="plot_out" default="$(optenv PWD /tmp)/results/plots/parking"/>
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/parking.launch', numbers=dict(max_speed='m/s', dashboard_port='a TCP port, 0 = any free one'), positive=('max_speed',))) or True)"/>

  <node if="$(arg plot)" pkg="visual_servoing_tesse" type="plot_errors.py" name="plot_errors"
        output="screen" args="--out $(arg plot_out)"/>

  <include file="$(find visual_servoing_tesse)/launch/include/camera.xml">
    <arg name="camera" value="$(arg camera)"/>
    <arg name="sim" value="$(arg sim)"/>
  </include>

  <include file="$(find visual_servoing_tesse)/launch/include/tesse.xml">
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="track" value="$(arg track)"/>
    <arg name="scene" value="$(arg scene)"/>
    <arg name="bridge_args" value="$(arg bridge_args)"/>
    <arg name="sim_args" value="$(arg sim_args)"/>
  </include>

  <node if="$(arg cone_detector)" pkg="visual_servoing_tesse" type="cone_detector.py" name="cone_detector"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/cone_detector.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <param name="csv_path" value="$(arg csv_path)"/>
  </node>

  <node if="$(arg homography)" pkg="visual_servoing_tesse" type="homography_node.py" name="homography_node"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/homography.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <param name="csv_path" value="$(arg csv_path)"/>
  </node>

  <include if="$(arg controller)" file="$(find visual_servoing_tesse)/launch/parking_controller.launch">
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="drive_topic" value="$(arg drive_topic)"/>
    <arg name="racecar" value="$(eval camera == 'zed')"/>
    <arg name="camera_file" value="$(arg camera_file)"/>
    <arg name="mode" value="parking"/>
    <arg name="max_speed" value="$(arg max_speed)"/>
    <arg name="gains_file" value="$(arg gains_file)"/>
  </include>

  <include if="$(arg dashboard)" file="$(find visual_servoing_tesse)/launch/dashboard.launch">
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="camera_file" value="$(arg camera_file)"/>
    <arg name="host" value="$(arg dashboard_host)"/>
    <arg name="port" value="$(arg dashboard_port)"/>
    <arg name="controller_mode" value="parking"/>
  </include>
</launch>
