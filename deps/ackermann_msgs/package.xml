<?xml version="1.0"?>
<package format="2">
  <name>ackermann_msgs</name>
  <version>1.0.2</version>
  <description>
    ROS messages for robots using Ackermann steering: the definitions of the upstream
    ackermann_msgs package (same field text, so the same md5 sums). visual_servoing_tesse's
    build adds this package to its workspace only where the system has no ackermann_msgs
    (Debian 12 ships none; ROS Noetic on Ubuntu has ros-noetic-ackermann-msgs).
  </description>
  <maintainer email="visual-servoing-tesse@users.noreply.github.com">visual_servoing_tesse developers</maintainer>
  <license>BSD</license>
  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
