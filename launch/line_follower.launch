<!-- Module 4, everything: the TESSE side, line_finder, homography_node, and parking_controller
     in mode line_follow chasing the lane's lookahead point.
       roslaunch visual_servoing_tesse line_follower.launch [speed:=2.0] [camera:=seg|rgb|zed] [sim:=builtin|tesse|none]
                 [track:=line_follower_flat] [sim_args:="sim/rate_factor=2"]
                 [controller:=false] [dashboard:=true]
                 [line_finder:=false] [homography:=false]   (bring your own node: README)
     The lookahead distance grows with the speed, lookahead = lookahead_base +
     lookahead_per_speed * speed (5 m at 2 m/s, 6 m at 4 m/s), and is given to both the
     homography node (lookahead_distance) and the line finder (finder/tangent_at_m: the
     tangent of the fitted lane curve is output at that range). The two numbers are
     params/lookahead.yaml's, which the offline evaluation reads too (evaluation/scenarios.py
     lookahead_law). Perception nodes respawn. -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="camera" default="seg"/>       <!-- seg | rgb | zed (include/camera.xml) -->
  <arg name="camera_file" default="$(eval find('visual_servoing_tesse') + '/params/camera_' + (camera if camera in ('seg', 'rgb', 'zed') else 'seg') + '.yaml')"/>
  <arg name="sim" default="$(eval 'none' if camera == 'zed' else 'builtin')"/>
  <arg name="track" default="line_follower_flat"/>
  <arg name="scene" default="1"/>         <!-- sim:=tesse: the bridge's initial_scene (1 = Windridge City) -->
  <arg name="bridge_args" default=""/>    <!-- sim:=tesse: "client_ip=... self_ip=..." (include/tesse.xml) -->
  <arg name="sim_args" default=""/>
  <arg name="speed" default="2.0"/>                   <!-- [m/s] -->
  <!-- the lookahead law's two numbers: params/lookahead.yaml's (launch/include/yaml_arg.py) -->
  <arg name="lookahead_base" default="$(eval (lambda ns, src: exec(src, ns) or ns['value'])(dict(path=find('visual_servoing_tesse') + '/params/lookahead.yaml', key='lookahead_base'), open(dirname() + '/include/yaml_arg.py').read()))"/>          <!-- [m] -->
  <arg name="lookahead_per_speed" default="$(eval (lambda ns, src: exec(src, ns) or ns['value'])(dict(path=find('visual_servoing_tesse') + '/params/lookahead.yaml', key='lookahead_per_speed'), open(dirname() + '/include/yaml_arg.py').read()))"/>     <!-- [s] -->
  <!-- roslaunch ignores an argument name the file does not declare: refuse it, and values
       that cannot work, before any node starts (launch/include/check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/include/check_args.py').read(), dict(given=locals(), launch_file=dirname() + '/line_follower.launch', numbers=dict(speed='m/s', lookahead_base='m', lookahead_per_speed='s'), positive=('speed',))) or True)"/>
  <arg name="lookahead" default="$(eval float(arg('lookahead_base')) + float(arg('lookahead_per_speed')) * float(arg('speed')))"/>
  <arg name="csv_path" default=""/>   <!-- label map: "" = the course's full mapping at the package root when there (scripts/course_files.py), else params/tesse_labels.csv -->
  <!-- the controller's drive topic: "" = params_tesse.yaml's (/tesse/drive); camera:=zed:
       params/racecar.yaml's (the racecar's navigation input of its ackermann_cmd_mux) -->
  <arg name="drive_topic" default=""/>
  <arg name="gains_file" default=""/>   <!-- a gains overlay for the controller (docs/tuning.md) -->
  <arg name="line_finder" default="true"/>   <!-- false: no line_finder; run your own (publishing /lane_line) -->
  <arg name="homography" default="true"/>   <!-- false: no homography_node; run your own (publishing /relative_cone) -->
  <arg name="controller" default="true"/>   <!-- false: sim + perception only (start it later:
       parking_controller.launch mode:=line_follow speed:=...) -->
  <arg name="dashboard" default="false"/>   <!-- true: the browser dashboard (dashboard.launch) -->
  <arg name="dashboard_host" default="127.0.0.1"/>
  <arg name="dashboard_port" default="8080"/>
  <!-- true: record /parking_error from the start of the run (plot_errors.py, started before
       the other nodes) and write PLOT_OUT.png and .csv when the launch ends (Ctrl-C) -->
  <arg name="plot" default="false"/>
  <arg name="plot_out" default="$(optenv PWD /tmp)/results/plots/line_follower"/>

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

  <node if="$(arg line_finder)" pkg="visual_servoing_tesse" type="line_finder.py" name="line_finder"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/line_finder.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <param name="csv_path" value="$(arg csv_path)"/>
    <param name="finder/tangent_at_m" value="$(arg lookahead)"/>
  </node>

  <node if="$(arg homography)" pkg="visual_servoing_tesse" type="homography_node.py" name="homography_node"
        output="screen" respawn="true" respawn_delay="1">
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/params_tesse.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/topics.yaml"/>
    <rosparam command="load" file="$(find visual_servoing_tesse)/params/homography.yaml"/>
    <rosparam command="load" file="$(arg robot_file)" ns="robot"/>
    <rosparam command="load" file="$(arg camera_file)"/>
    <param name="csv_path" value="$(arg csv_path)"/>
    <param name="lookahead_distance" value="$(arg lookahead)"/>
  </node>

  <include if="$(arg controller)" file="$(find visual_servoing_tesse)/launch/parking_controller.launch">
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="drive_topic" value="$(arg drive_topic)"/>
    <arg name="racecar" value="$(eval camera == 'zed')"/>
    <arg name="camera_file" value="$(arg camera_file)"/>
    <arg name="mode" value="line_follow"/>
    <arg name="speed" value="$(arg speed)"/>
    <arg name="gains_file" value="$(arg gains_file)"/>
  </include>

  <include if="$(arg dashboard)" file="$(find visual_servoing_tesse)/launch/dashboard.launch">
    <arg name="robot_file" value="$(arg robot_file)"/>
    <arg name="camera_file" value="$(arg camera_file)"/>
    <arg name="host" value="$(arg dashboard_host)"/>
    <arg name="port" value="$(arg dashboard_port)"/>
    <arg name="controller_mode" value="line_follow"/>
    <arg name="controller_speed" value="$(arg speed)"/>
  </include>
</launch>
