# The package's own topic names, each given once (the TESSE bridge's and the course's are in
# params/params_tesse.yaml). The launch files load params_tesse.yaml and this file into the
# private namespace of every node that talks on topics; each node takes the keys it uses
# (node_params.COMMON_KEYS) and ignores the others. Offline tools read both files through
# visual_servoing_tesse/topics.py (load_topics). Rename a topic here, not in a node's YAML.

# --- perception (cone_detector -> homography_node -> parking_controller)
cone_px_topic: /relative_cone_px              # geometry_msgs/PointStamped: the cone's ground contact [px] (the course's)
cone_box_topic: /relative_cone_box            # visual_servoing_tesse/ConeObservation: box + flags (close range)
cone_debug_image_topic: /cone_debug_img       # sensor_msgs/Image rgb8: mask, box and point (rqt_image_view)
cone_heartbeat_topic: /cone_detector/heartbeat   # std_msgs/Header per usable frame: the controller's camera watchdog (parking)
cone_topic: /relative_cone                    # visual_servoing_tesse/cone_location [m] in base_link_gt (the course's)
cone_stamped_topic: /relative_cone_stamped    # geometry_msgs/PointStamped [m], the image's stamp: the controller's target
cone_marker_topic: /cone_marker               # visualization_msgs/Marker for rviz
cone_size_topic: /homography_node/cone_size   # geometry_msgs/Vector3 (height, r_base, r_top) learned, latched
lane_debug_image_topic: /lane_debug_img       # sensor_msgs/Image rgb8: lane mask, Hough segments and the line
lane_heartbeat_topic: /line_finder/heartbeat  # std_msgs/Header per usable frame: the controller's camera watchdog (line_follow)
cone_preview_topic: /cone_detector/preview/compressed   # sensor_msgs/CompressedImage: small JPEG while subscribed (dashboard)
lane_preview_topic: /line_finder/preview/compressed     # sensor_msgs/CompressedImage: small JPEG while subscribed (dashboard)

# --- controller (parking_controller)
parking_error_topic: /parking_error           # visual_servoing_tesse/parking_error (rqt_plot; the course's)
cross_track_topic: /line_follow/cross_track_error   # std_msgs/Float32 [m] the car's own estimate (line_follow)
phase_topic: /parking_controller/phase        # std_msgs/String, latched: idle / search / approach / ... / paused
controller_drive_topic: /parking_controller/drive   # ackermann_msgs/AckermannDriveStamped: the controller's commands, which drive_watchdog forwards to drive_topic (or zeroes)

# --- the RGB camera (camera:=rgb; TESSE's left camera, the built-in simulator's too)
rgb_cam_topic: /tesse/left_cam/rgb/image_raw  # sensor_msgs/Image rgb8
rgb_cam_info_topic: /tesse/left_cam/camera_info   # sensor_msgs/CameraInfo

# --- the built-in simulator's own (tesse_sim; not TESSE's)
gt_cone_topic: /tesse_sim/ground_truth/cone   # geometry_msgs/PointStamped: the cone's centre in base_link_gt
gt_pose_topic: /tesse_sim/ground_truth/pose   # geometry_msgs/PoseStamped: base_link_gt in the world
gt_lane_topic: /tesse_sim/ground_truth/lane   # nav_msgs/Path, latched: the lane line in the world
gt_cross_track_topic: /tesse_sim/ground_truth/cross_track_error   # std_msgs/Float32 [m]
sim_markers_topic: /tesse_sim/markers         # visualization_msgs/MarkerArray, latched: the world for rviz
rtf_topic: /tesse_sim/real_time_factor        # std_msgs/Float32: sim seconds per wall second
camera_enabled_topic: /tesse_sim/camera_enabled   # std_msgs/Bool in: false = camera outage (fault tests)
