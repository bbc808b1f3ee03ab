# camera:=seg (the default): TESSE's segmentation camera. The launch files load this file
# into every perception node (cone_detector, homography_node, line_finder) after the node's
# own YAML; each node takes the keys it has (node_params.COMMON_KEYS, CAMERA_KEYS). The
# values equal the nodes' defaults: seg mode is unchanged by it.
camera_topics: seg_cam                           # params_tesse.yaml's seg_cam_topic, seg_cam_info_topic
detector_mode: seg                               # cone_detector: the cone label's color
lane_mask: label                                 # line_finder: the lane label's color
camera: seg_cam                                  # whose mount (robot.yaml cameras:)
