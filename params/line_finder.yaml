# line_finder node, loaded into its private namespace by launch/line_finder.launch
# (with params/params_tesse.yaml: lane_semantic_label, topics; params/topics.yaml; csv_path; and
# params/robot.yaml into ~robot: the camera's mount). Unknown keys, wrong types and
# out-of-range values fail at start-up; a key left out takes its default. Defaults and
# bounds are declared once, in node_params.LineFinderNodeParams and vision/lane.py
# LaneFinderParams (finder:); this file lists every key at that default
# (test/test_config.py keeps the two equal).
hood_label: body                      # the ego car's hood, masked out ("" = none)
preview:                              # the preview on topics.yaml's lane_preview_topic
  rate: 10.0                          # [Hz] at most this many previews a second (by the images' stamps)
  scale: 0.5                          # [-] of the camera's width and height
  quality: 70                         # [-] JPEG quality
color_order: auto                     # auto: RGB or BGR data checked against the CSV's colors; as_labelled
camera_info_adopt_after: 5.0          # [s] a changed camera_info is used once it persisted this long
lane_mask: label                      # label: lane_semantic_label's color in the seg image;
                                      # paint: white/yellow road paint in an RGB image
                                      # (paint: section below; docs/rgb_lane.md)
camera_topics: seg_cam                # seg_cam: params_tesse.yaml's seg_cam_topic; rgb_cam: topics.yaml's rgb_cam_topic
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
paint:                                # lane_mask: paint only (vision/paint.py)
  near_m: 4.5                         # [m] nearest ground x used; the hood covers nearer rows
  blur_px: 3                          # [px] smoothing against sensor noise (odd)
  background_m: 1.0                   # [m] asphalt background window, wider than any stripe
  min_contrast: 0.3                   # [-] paint is this much brighter than the asphalt (ratio)
  strong_contrast: 0.6                # [-] each patch of paint has a pixel this much brighter
  min_contrast_dn: 15                 # [DN] and at least this many 8-bit units brighter
  white_max_saturation: 0.30          # [-] white paint: saturation at most this
  yellow_hue_lo_deg: 30.0             # [deg] yellow paint: hue in lo..hi
  yellow_hue_hi_deg: 70.0             # [deg]
  yellow_min_saturation: 0.25         # [-] and saturation at least this
  hole_m: 0.12                        # [m] worn gaps bridged when measuring a stripe's width
  min_width_m: 0.03                   # [m] narrower paint runs are noise
  max_width_m: 0.42                   # [m] wider runs are no painted line (crosswalk: 0.5)
  crosswalk_paint_m: 1.5              # [m] a row with more paint side by side crosses a crosswalk
  crosswalk_window_m: 3.5             # [m] counted within this of the camera, either side
  corridor_m: 1.2                     # [m] tracking gate: half-width about the last fit
  acquire_m: 2.0                      # [m] half-width about the car's axis with no recent fit
  forget_after: 20                    # [frames] without a line before the last fit is dropped
