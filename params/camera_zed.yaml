# camera:=zed: the real racecar's ZED stereo camera (its left color image), with sim:=none
# (docs/real_racecar.md). Loaded by the launch files into every perception node after its
# own YAML; each node takes the keys it has (node_params.COMMON_KEYS, CAMERA_KEYS). Copy this
# file, measure your car and pass yours: camera_file:=/path/to/my_zed.yaml.
camera_topics: seg_cam                              # the course's keys, set to the ZED's here:
seg_cam_topic: /zed/zed_node/rgb/image_rect_color   # zed_wrapper's rectified left color (bgra8 is fine)
seg_cam_info_topic: /zed/zed_node/rgb/camera_info
detector_mode: color                                # cone_detector: Module 1's color segmentation
lane_mask: paint                                    # line_finder: white/yellow road paint
paint:
  near_m: 0.0                                       # [m] no hood in view: every ground row is used
color_detector:
  hood_top: 10.0                                    # [-] the ZED sees no hood: only the image bottom hides the base
hood_top: 10.0                                      # [-] homography_node: no hood either
camera: zed                                         # whose mount (robot.yaml cameras:); ASSUMED, not
                                                    # measured: measure yours and write it there
