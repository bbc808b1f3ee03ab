# The course's params_tesse.yaml keys (topic names of the TESSE bridge and the lab), all of
# them; the skeleton keeps this file at the package root: ../params_tesse.yaml links here.
scan_topic: /tesse/front_lidar/scan
drive_topic: /tesse/drive
odometry_topic: /tesse/odom
seg_cam_topic: /tesse/seg_cam/rgb/image_raw
seg_cam_info_topic: /tesse/seg_cam/camera_info
depth_cam_topic: /tesse/depth_cam/mono/image_raw     # sensor_msgs/Image (no node here reads it)
depth_cam_info_topic: /tesse/depth_cam/camera_info   # sensor_msgs/CameraInfo
lane_line_topic: /lane_line
lane_semantic_label: "Decal_Road_Border_left(Clone)"
