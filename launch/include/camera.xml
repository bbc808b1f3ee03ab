<!-- Checks the task launch files' camera arg (each loads params/camera_<camera>.yaml, or
     camera_file:=, into its perception nodes):
       camera:=seg   TESSE's segmentation camera (default): the label-color detectors
       camera:=rgb   TESSE's left RGB camera (/tesse/left_cam/rgb/image_raw): Module 1's color
                     cone detector (and the lane paint finder)
       camera:=zed   the real racecar's ZED (/zed/zed_node/rgb/image_rect_color), with sim:=none
     With camera:=zed the task files default to sim:=none; camera:=zed with sim:=builtin or
     sim:=tesse given explicitly stops the launch with a message (a simulator's car and the
     real car must not both get the drive commands).
     A .xml file, not .launch: a part of the task files, not one to start (roslaunch's TAB
     completion offers .launch and .test files). -->
<launch>
  <arg name="camera" default="seg"/>
  <arg name="sim" default="builtin"/>
  <!-- a wrong camera, or camera:=zed with a simulator, stops the launch before any node
       starts, with one line (check_args.py) -->
  <group if="$(eval exec(open(dirname() + '/check_args.py').read(), dict(given=locals(), choices=dict(camera=('seg', 'rgb', 'zed')), checks=[(camera == 'zed' and sim != 'none', 'launch argument sim:=%s is not one of: none (camera:=zed is the real racecar)' % sim)])) or True)"/>
</launch>
