<!-- The browser dashboard (scripts/dashboard_node.py): camera with the detector's overlay,
     top-down view, rqt_plot-like plots, the controller's phase, params and start/stop, teleop.
       roslaunch visual_servoing_tesse parking.launch controller:=false     # or dashboard:=true
       roslaunch visual_servoing_tesse dashboard.launch                      # open http://127.0.0.1:8080
     host:=127.0.0.1 by default. Over SSH use a tunnel (ssh -L 8080:127.0.0.1:8080 robot)
     rather than host:=0.0.0.0, which logs a warning: ROS 1 and this page have no authentication.
     port:=0 picks a free port (the URL is the param /dashboard/url). See docs/dashboard.md. -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="host" default="127.0.0.1"/>
  <arg name="port" default="8080"/>
  <arg name="fps" default="10"/>                      <!-- [1/s] camera frames to the page, at most -->
  <arg name="scale" default="0.5"/>                   <!-- the stream's size / the camera's (1 = full size) -->
  <arg name="controller_mode" default="parking"/>     <!-- what the Start button launches -->
  <arg name="controller_speed" default="2.0"/>        <!-- [m/s] line_follow's speed -->
  <arg name="camera" default="seg"/>                  <!-- seg | rgb | zed: the raw camera topic and the mount -->
  <arg name="camera_file" default="$(eval find('visual_servoing_tesse') + '/params/camera_' + (camera if camera in ('seg', 'rgb', 'zed') else 'seg') + '.yaml')"/>
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/dashboard.launch', numbers=dict(port='a TCP port, 0 = any free one', fps='1/s', scale='a fraction of the camera size', controller_speed='m/s'))) or True)"/>
  <node pkg="visual_servoing_tesse" type="dashboard_node.py" name="dashboard" output="screen">
    <param name="host" value="$(arg host)"/>
    <param name="port" value="$(arg port)"/>
    <param name="fps" value="$(arg fps)"/>
    <param name="scale" value="$(arg scale)"/>
    <param name="controller_mode" value="$(arg controller_mode)"/>
    <param name="controller_speed" value="$(arg controller_speed)"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <!-- the topic names (the camera, odometry, drive, perception, ground truth), then the
         camera file (camera_topics: which camera's image; camera: whose mount) -->
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <!-- homography_node's params: its box_preferred_for picks box or pixel for the overlay -->
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/homography.yaml" ns="homography"/>
  </node>
</launch>
