# cone_detector node, loaded into its private namespace by launch/cone_detector.launch
# (with params/params_tesse.yaml and params/topics.yaml: every topic name; csv_path; and
# params/robot.yaml into ~robot: the camera's mount). Unknown keys, wrong types and out-of-range
# values fail at start-up; a key left out takes its default. Defaults and bounds are declared
# once, in node_params.ConeDetectorNodeParams, vision/cone.py ConeDetectorParams (detector:) and
# vision/cone_rgb.py ColorConeParams (color_detector:); this file lists every key at that default
# (test/test_config.py keeps the two equal). The launch files' camera:=seg|rgb|zed loads
# params/camera_<camera>.yaml after this file: its camera_topics and detector_mode win.
cone_label: model                     # the cone's label in the mapping CSV (194, 253, 94)
hood_label: body                      # the ego car's hood; "" = only the image bottom hides the base
preview:                              # the preview on topics.yaml's cone_preview_topic
  rate: 10.0                          # [Hz] at most this many previews a second (by the images' stamps)
  scale: 0.5                          # [-] of the camera's width and height
  quality: 70                         # [-] JPEG quality
color_order: auto                     # auto: RGB or BGR data checked against the CSV's colors (seg mode); as_labelled
camera_info_adopt_after: 5.0          # [s] a changed camera_info is used once it persisted this long
detector_mode: seg                    # seg: the cone label's exact color; color: Module 1's color
                                      # segmentation (vision/cone_color.py) on an RGB camera
detector:                             # seg mode
  color_tolerance: 3                  # [RGB units] max |channel - label color|; Guard is 22 away
  min_area_px: 6                      # [px] smaller blobs are specks
  min_fill: 0.35                      # [-] blob pixels / box pixels (a cone fills ~0.6)
  max_width_over_height: 3.0          # [-] wider boxes are not a whole cone (unless hood-cut)
  edge_margin_px: 1                   # [px] this close to the border/hood counts as touching
color_detector:                       # color mode
  hood_top: 0.3592                    # [-] hood edge, tan below the optical axis at the centre column (10: no hood)
  hood_curve: 0.061                   # [-] hood edge curvature: y_n = hood_top + hood_curve * x_n^2
  edge_margin_px: 1                   # [px] this close to the border/hood counts as touching
  min_cone_height: 0.6                # [m] a box shorter than such a cone standing on its lowest row is hood-cut
  box_grow_px: 0                      # [px] added to the cone pixels' extent on every side
  downscale: 1                        # [-] look for the cone at 1/downscale of the frame (photos: 2)
  min_area_frac: 5.0e-5               # [-] smallest cone, fraction of the frame's pixels
  seed_top_px: 24                     # [px] the lit face's value: at least this many brightest orange pixels
  seed_top: 0.5                       # [-] ... and this top fraction of them (the median: not a sunlit rim)
camera_topics: seg_cam                # seg_cam: params_tesse.yaml's seg_cam_topic; rgb_cam: topics.yaml's rgb_cam_topic
camera: seg_cam                       # whose mount (robot.yaml cameras:) color mode's box-height check uses
