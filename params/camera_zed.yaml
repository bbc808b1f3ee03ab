# camera:=zed: the real racecar's ZED stereo camera (its left color image), with sim:=none
# (docs/real_racecar.md). Loaded by the launch files into every perception node after its
# own YAML; each node takes the keys it has (node_params.COMMON_KEYS, CAMERA_KEYS). Copy this
# file, measure your car and pass yours: camera_file:=/path/to/my_zed.yaml.
seg_cam_topic: /zed/zed_node/rgb/image_rect_color   # zed_wrapper's rectified left color (bgra8 is fine)
seg_cam_info_topic: /zed/zed_node/rgb/camera_info
detector_mode: color                                # cone_detector: Module 1's color segmentation
lane_mask: paint                                    # line_finder: white/yellow road paint
paint:
  near_m: 0.0                                       # [m] no hood in view: every ground row is used
color_detector:
  hood_top: 10.0                                    # [-] the ZED sees no hood: only the image bottom hides the base
camera_mount:
  # ASSUMED, not measured: the MIT RSS racecar (1/10 scale) carries the ZED on the front of
  # its top plate, looking level; base_link = the rear axle's centre on the ground. The left
  # lens (the color image's) is half the 12 cm stereo baseline left of the body's centre.
  # Measure yours: the homography is only as good as these three numbers.
  x: 0.30                                           # [m] forward of base_link
  y: 0.06                                           # [m] left
  z: 0.16                                           # [m] lens above the ground
