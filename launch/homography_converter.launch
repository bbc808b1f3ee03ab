<!-- The course skeleton's name for the homography launch file: the same node, homography_node.launch.
       roslaunch visual_servoing_tesse homography_converter.launch [camera:=seg|rgb|zed] [sim:=builtin|tesse|none] [track:=big_cone_parking]
     Every arg is homography_node.launch's (passed on unchanged). -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>
  <arg name="camera" default="seg"/>
  <arg name="camera_file" default="$(eval find('visual_servoing_tesse') + '/params/camera_' + (camera if camera in ('seg', 'rgb', 'zed') else 'seg') + '.yaml')"/>
  <arg name="sim" default="$(eval 'none' if camera == 'zed' else 'builtin')"/>
  <arg name="track" default="big_cone_parking"/>
  <arg name="scene" default="1"/>
  <arg name="bridge_args" default=""/>
  <arg name="csv_path" default=""/>   <!-- label map: "" = the course's full mapping at the package root when there (scripts/course_files.py), else params/tesse_labels.csv -->
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/homography_converter.launch')) or True)"/>
  <include file="$(find visual_servoing_tesse)/launch/homography_node.launch" pass_all_args="true"/>
</launch>
