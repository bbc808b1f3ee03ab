<!-- Checks the task launch files' camera arg (each loads params/camera_<camera>.yaml, or
     camera_file:=, into its perception nodes):
       camera:=seg   TESSE's segmentation camera (default): the label-color detectors
       camera:=rgb   TESSE's left RGB camera (/tesse/left_cam/rgb/image_raw): Module 1's color
                     cone detector (and the lane paint finder)
       camera:=zed   the real racecar's ZED (/zed/zed_node/rgb/image_rect_color), with sim:=none
     With camera:=zed the task files default to sim:=none; camera:=zed with sim:=builtin or
     sim:=tesse given explicitly stops the launch with a message (a simulator's car and the
     real car must not both get the drive commands). -->
<launch>
  <arg name="camera" default="seg"/>
  <arg name="sim" default="builtin"/>
  <group unless="$(eval camera in ('seg', 'rgb', 'zed'))">
    <node pkg="visual_servoing_tesse" type="bad_arg.py" name="bad_camera_arg" required="true"
          args="camera '$(arg camera)' seg rgb zed"/>
  </group>
  <group if="$(eval camera == 'zed' and sim != 'none')">
    <node pkg="visual_servoing_tesse" type="bad_arg.py" name="bad_sim_for_zed" required="true"
          args="sim '$(arg sim)' 'none (camera:=zed is the real racecar)'"/>
  </group>
</launch>
