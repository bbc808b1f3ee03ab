# homography_node, loaded into its private namespace by launch/homography_node.launch
# (with params/params_tesse.yaml and params/topics.yaml: every topic name; and params/robot.yaml into ~robot: the camera's mount and
# the cone prior). Unknown keys, wrong types and out-of-range values fail at start-up; a key
# left out takes its default. Defaults and bounds are declared once, in
# node_params.HomographyNodeParams; this file lists every key at that default
# (test/test_config.py keeps the two equal).
base_frame: base_link_gt
lookahead_distance: 6.0               # [m] from base_link_gt; keep = line_finder's finder.tangent_at_m
max_age: 0.5                          # [s] older inputs are dropped (0 = no check)
box_preferred_for: 1.0                # [s] ignore the cone pixel this long after a box
learn_cone_size: true                 # learn the cone's size (prior: robot.yaml's) from full views, publish ~cone_size
edge_offset_px: 0.5                   # [px] box edge = last cone pixel +- this (pixel-centre fill)
refine: true                          # fit every visible box edge (false: ground contact only)
camera_info_adopt_after: 5.0          # [s] a changed camera_info is used once it persisted this long
hood_top: 0.3592                      # [-] hood edge, tan below the optical axis at the centre column (10: no hood)
hood_curve: 0.061                     # [-] hood edge curvature: y_n = hood_top + hood_curve * x_n^2
hood_margin_px: 2.0                   # [px] a cone pixel this close above the hood edge is on it: dropped (no boxes)
camera_topics: seg_cam                # seg_cam: params_tesse.yaml's seg_cam_info_topic; rgb_cam: topics.yaml's
camera: seg_cam                       # whose mount (robot.yaml cameras:) the homography uses
