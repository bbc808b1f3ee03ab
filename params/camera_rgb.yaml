# camera:=rgb: TESSE's left RGB camera (the built-in simulator publishes it too; lighting by
# sim_args:="rgb_camera/lighting_seed=3"). Loaded by the launch files into every perception
# node after its own YAML; each node takes the keys it has (node_params.COMMON_KEYS,
# CAMERA_KEYS). Same mount and hood as the seg camera.
camera_topics: rgb_cam                           # topics.yaml's rgb_cam_topic, rgb_cam_info_topic
detector_mode: color                             # cone_detector: Module 1's color segmentation
lane_mask: paint                                 # line_finder: white/yellow road paint
camera: left_cam                                 # whose mount (robot.yaml cameras:): homography_node,
                                                 # line_finder, cone_detector
