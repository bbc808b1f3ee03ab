<!-- Brings up the TESSE side for every task launch file:
       sim:=builtin  this package's headless TESSE stand-in (default)
       sim:=tesse    the real simulator through tesse_ros_bridge, as the course's files do
       sim:=none     nothing: someone else provides the /tesse/* topics -->
<launch>
  <arg name="sim" default="builtin"/>
  <arg name="track" default="big_cone_parking"/>
  <arg name="sim_args" default=""/>
  <param name="/track" value="$(arg track)"/>
  <group if="$(eval sim == 'builtin')">
    <include file="$(find visual_servoing_tesse)/launch/sim.launch" pass_all_args="true"/>
  </group>
  <group if="$(eval sim == 'tesse')">
    <include file="$(find tesse_ros_bridge)/launch/tesse_bridge.launch"/>
  </group>
  <group unless="$(eval sim in ('builtin', 'tesse', 'none'))">
    <node pkg="visual_servoing_tesse" type="bad_arg.py" name="bad_sim_arg" required="true"
          args="sim '$(arg sim)' builtin tesse none"/>
  </group>
</launch>
