<!-- Homography (Module 2): /relative_cone_px, /relative_cone_box, /lane_line -> /relative_cone, /cone_marker.
       roslaunch visual_servoing_tesse homography_node.launch [camera:=seg|rgb|zed] [sim:=builtin|tesse|none] [track:=big_cone_parking]
     The TESSE side comes up through include/tesse.xml (sim:=none: someone else's).
     Params: params/params_tesse.yaml (the course's keys), params/homography.yaml and csv_path,
     all in the node's private namespace, and params/robot.yaml in ~robot (the camera mount). -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="camera" default="seg"/>       <!-- seg | rgb | zed (include/camera.xml) -->
  <arg name="camera_file" default="$(eval find('visual_servoing_tesse') + '/params/camera_' + (camera if camera in ('seg', 'rgb', 'zed') else 'seg') + '.yaml')"/>
  <arg name="sim" default="$(eval 'none' if camera == 'zed' else 'builtin')"/>
  <arg name="track" default="big_cone_parking"/>
  <arg name="scene" default="1"/>         <!-- sim:=tesse: the bridge's initial_scene (1 = Windridge City) -->
  <arg name="bridge_args" default=""/>    <!-- sim:=tesse: "client_ip=... self_ip=..." (include/tesse.xml) -->
  <arg name="csv_path" default=""/>   <!-- label map: "" = the course's full mapping at the package root when there (scripts/course_files.py), else params/tesse_labels.csv -->
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/homography_node.launch')) or True)"/>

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
  </include>

  <node pkg="visual_servoing_tesse" type="homography_node.py" name="homography_node" output="screen">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/homography.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <param name="csv_path" value="$(arg csv_path)"/>
  </node>
</launch>
