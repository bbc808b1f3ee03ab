# line_finder node, loaded into its private namespace by launch/line_finder.launch
# (with params/params_tesse.yaml: lane_semantic_label, topics; csv_path; and
# params/robot.yaml into ~robot: the camera's mount). Unknown keys, wrong types and
# out-of-range values fail at start-up; a key left out takes its default. Defaults and
# bounds are declared once, in node_params.LineFinderNodeParams and vision/lane.py
# LaneFinderParams (finder:); this file lists every key at that default
# (test/test_config.py keeps the two equal).
hood_label: body                      # the ego car's hood, masked out ("" = none)
debug_image_topic: /lane_debug_img    # rgb8 mask, Hough segments and the line
heartbeat_topic: ~heartbeat           # std_msgs/Header per usable frame: the controller's camera watchdog
color_order: auto                     # auto: RGB or BGR data checked against the CSV's colors; as_labelled
camera_info_adopt_after: 5.0          # [s] a changed camera_info is used once it persisted this long
camera: seg_cam                       # whose mount (robot.yaml cameras:) the ground fit uses
finder:
  color_tolerance: 3                  # [RGB units]; crosswalk paint is 48 away on blue
  sky_margin_px: 2                    # [px] rows right below the horizon ignored
  fit_far_m: 20.0                     # [m] farthest ground point used (x in base_link_gt)
  dilate_px: 5                        # [px] dilation kernel before Hough
  hough_threshold: 12                 # [votes]
  hough_min_length_px: 10             # [px]
  hough_max_gap_px: 15                # [px]
  max_heading_deg: 70.0               # [deg] segments more across the car are not the lane
  window_m: 0.45                      # [m] half-width of the per-row window about the curve
  seed_window_m: 1.0                  # [m] trim distance of the seed fit
  curve_min_span_m: 5.0               # [m] shorter point spans get a straight fit
  max_curvature: 0.1                  # [1/m] tighter fits are refitted straight
  tangent_at_m: 6.0                   # [m] output the tangent here (= homography lookahead_distance)
  fit_sigma_m: 5.0                    # [m] points weigh exp(-((range - tangent_at_m)/sigma)^2/2)
  min_rows: 4                         # [rows] fewer lane rows: no line
