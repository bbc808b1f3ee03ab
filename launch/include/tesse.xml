<!-- Brings up the TESSE side for every task launch file:
       sim:=builtin  this package's headless TESSE stand-in (default)
       sim:=tesse    the real simulator through tesse_ros_bridge, as the course's files do
       sim:=none     nothing: someone else provides the /tesse/* topics
     With sim:=tesse:
       scene:=N             the bridge's initial_scene (the course's launch files: 1 is
                            Windridge City, the lab's scene, 2 is the test scene)
       bridge_args:="client_ip=10.0.0.5 self_ip=10.0.0.7"
                            name=value pairs (not name:=value: roslaunch drops a value
                            holding ":="), each forwarded as an <arg> of tesse_bridge.launch;
                            the names it forwards are listed below (any other name stops the
                            launch, naming it). A name the installed bridge does not declare
                            makes roslaunch stop with "unused args".
     docs/real_tesse.md: what the bridge's launch file takes, and running it on another
     machine or container.
     A .xml file, not .launch: a part of the task files, not one to start (roslaunch's TAB
     completion offers .launch and .test files). -->
<launch>
  <arg name="robot_file" default="$(find visual_servoing_tesse)/params/robot.yaml"/>   <!-- the robot description (docs/real_racecar.md: your own car) -->
  <arg name="sim" default="builtin"/>
  <arg name="track" default="big_cone_parking"/>
  <arg name="sim_args" default=""/>
  <arg name="scene" default="1"/>          <!-- sim:=tesse: initial_scene, 1 = Windridge City -->
  <arg name="bridge_args" default=""/>     <!-- sim:=tesse: "name=value ..." for the bridge -->
  <!-- entries of bridge_args that are not name=value with a forwarded name (not settable) -->
  <arg name="bad_bridge_args"
       value="$(eval ' '.join([a for a in str(bridge_args).split() if '=' not in a or a.split('=')[0] not in ('client_ip', 'self_ip', 'position_port', 'metadata_port', 'image_port', 'udp_port', 'step_port', 'width', 'height', 'vertical_fov', 'frame_rate', 'speedup_factor', 'use_sim_time', 'enable_collision', 'enable_step_mode')]))"/>
  <param name="/track" value="$(arg track)"/>
  <!-- a wrong sim, scene or bridge_args entry stops the launch before any node starts, with
       one line (check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/check_args.py').read(), dict(given=locals(), choices=dict(sim=('builtin', 'tesse', 'none')), checks=[(sim == 'tesse' and not str(scene).isdigit(), 'launch argument scene:=%s is not one of: a scene index (1 = Windridge City, 2 = test scene)' % scene), (sim == 'tesse' and str(bad_bridge_args) != '', 'launch argument bridge_args:=%s is not one of: client_ip=... self_ip=... position_port=... metadata_port=... image_port=... udp_port=... step_port=... width=... height=... vertical_fov=... frame_rate=... speedup_factor=... use_sim_time=... enable_collision=... enable_step_mode=...' % bad_bridge_args)])) or True)"/>
  <group if="$(eval sim == 'builtin')">
    <include file="$(find visual_servoing_tesse)/launch/sim.launch" pass_all_args="true"/>
  </group>
  <group if="$(eval sim == 'tesse')">
    <include file="$(find tesse_ros_bridge)/launch/tesse_bridge.launch">
      <arg name="initial_scene" value="$(arg scene)"/>
      <arg if="$(eval ' client_ip=' in ' ' + str(bridge_args))" name="client_ip"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('client_ip=')][-1])"/>
      <arg if="$(eval ' self_ip=' in ' ' + str(bridge_args))" name="self_ip"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('self_ip=')][-1])"/>
      <arg if="$(eval ' position_port=' in ' ' + str(bridge_args))" name="position_port"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('position_port=')][-1])"/>
      <arg if="$(eval ' metadata_port=' in ' ' + str(bridge_args))" name="metadata_port"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('metadata_port=')][-1])"/>
      <arg if="$(eval ' image_port=' in ' ' + str(bridge_args))" name="image_port"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('image_port=')][-1])"/>
      <arg if="$(eval ' udp_port=' in ' ' + str(bridge_args))" name="udp_port"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('udp_port=')][-1])"/>
      <arg if="$(eval ' step_port=' in ' ' + str(bridge_args))" name="step_port"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('step_port=')][-1])"/>
      <arg if="$(eval ' width=' in ' ' + str(bridge_args))" name="width"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('width=')][-1])"/>
      <arg if="$(eval ' height=' in ' ' + str(bridge_args))" name="height"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('height=')][-1])"/>
      <arg if="$(eval ' vertical_fov=' in ' ' + str(bridge_args))" name="vertical_fov"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('vertical_fov=')][-1])"/>
      <arg if="$(eval ' frame_rate=' in ' ' + str(bridge_args))" name="frame_rate"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('frame_rate=')][-1])"/>
      <arg if="$(eval ' speedup_factor=' in ' ' + str(bridge_args))" name="speedup_factor"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('speedup_factor=')][-1])"/>
      <arg if="$(eval ' use_sim_time=' in ' ' + str(bridge_args))" name="use_sim_time"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('use_sim_time=')][-1])"/>
      <arg if="$(eval ' enable_collision=' in ' ' + str(bridge_args))" name="enable_collision"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('enable_collision=')][-1])"/>
      <arg if="$(eval ' enable_step_mode=' in ' ' + str(bridge_args))" name="enable_step_mode"
           value="$(eval [a.split('=', 1)[1] for a in str(bridge_args).split() if a.startswith('enable_step_mode=')][-1])"/>
    </include>
  </group>
</launch>
