<?xml version="1.0"?>
<package format="3">
  <name>visual_servoing_tesse</name>
  <version>0.1.0</version>
  <description>
    The MIT RSS lab "Vision in TESSE", done properly: orange-cone detection, pixel-to-ground
    homography, a parking controller and a lane-line follower for an Ackermann car, with a
    headless TESSE stand-in simulator for running, testing and demoing it.
  </description>
  <maintainer email="visual-servoing-tesse@users.noreply.github.com">visual_servoing_tesse developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <buildtool_depend condition="$ROS_PYTHON_VERSION == 3">python3-setuptools</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>ackermann_msgs</depend>
  <depend>dynamic_reconfigure</depend>

  <exec_depend>rospy</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>tf2_ros</exec_depend>
  <exec_depend>tf2_msgs</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>rosbag</exec_depend>
  <exec_depend condition="$ROS_PYTHON_VERSION == 3">python3-numpy</exec_depend>
  <exec_depend condition="$ROS_PYTHON_VERSION == 3">python3-opencv</exec_depend>
  <exec_depend condition="$ROS_PYTHON_VERSION == 3">python3-yaml</exec_depend>
  <exec_depend>rosnode</exec_depend>
  <exec_depend>rostopic</exec_depend>
  <exec_depend condition="$ROS_PYTHON_VERSION == 3">python3-aiohttp</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend condition="$ROS_PYTHON_VERSION == 3">python3-pytest</test_depend>
</package>
