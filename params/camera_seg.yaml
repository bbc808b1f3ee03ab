# camera:=seg (the default): TESSE's segmentation camera. The launch files load this file
# into every perception node (cone_detector, homography_node, line_finder) after the node's
# own YAML; each node takes the keys it has (node_params.COMMON_KEYS, CAMERA_KEYS). The
# values equal params_tesse.yaml's and the nodes' defaults: seg mode is unchanged by it.
seg_cam_topic: /tesse/seg_cam/rgb/image_raw      # the image topic (the course's key name)
seg_cam_info_topic: /tesse/seg_cam/camera_info
detector_mode: seg                               # cone_detector: the cone label's color
lane_mask: label                                 # line_finder: the lane label's color
camera: seg_cam                                  # whose mount (robot.yaml cameras:)
