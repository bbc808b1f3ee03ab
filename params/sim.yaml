# Built-in TESSE stand-in (scripts/tesse_sim_node.py), loaded into the node's private
# namespace by launch/sim.launch. Unknown keys, wrong types and out-of-range values fail; a
# key left out takes its default. Defaults and bounds are declared once, in the dataclasses:
# sim/simulator.py SimParams (sim:) and TopicParams (ros:), sim/renderer.py CameraParams
# (camera:), sim/rgb_renderer.py RgbCameraParams (rgb_camera:), sim/vehicle.py
# VehicleSimParams (vehicle:); this file lists every key at that default
# (test/test_config.py keeps the two equal). The car (geometry, limits), the seg camera's
# mount and the cone are the robot's: params/robot.yaml, which sim.launch loads into ~robot;
# the topic names are params/params_tesse.yaml's and params/topics.yaml's (sim.launch loads both).
# The spawn comes from the global /track param (sim.launch sets it from its track arg).
sim:
  image_rate: 20.0          # [Hz] seg-cam images (sim time), as TESSE's bridge
  odom_rate: 50.0           # [Hz] /tesse/odom, tf and ground-truth pose (sim time)
  physics_rate: 100.0       # [Hz] vehicle integration steps (sim time)
  clock_rate: 100.0         # [Hz] /clock ticks (sim time, at most physics_rate); fewer = faster
  rate_factor: 1.0          # [-] sim seconds per wall second; 0 = as fast as possible
  seed: -1                  # [-] -1: the track's named start; >= 0: a random start
  csv_path: ""              # segmentation mapping CSV; "" = the course's at the package root, else params/tesse_labels.csv
  raster_resolution: 0.02   # [m] cell of the world's ground-label raster
  start_time: 1.0           # [s] sim time at start (0 means "no time yet" to rospy)
  cone_height: -1.0         # [m] the simulated cone; -1 = robot.yaml's (tests draw others,
  cone_r_base: -1.0         # [m]   e.g. sim/cone_height=0.45: perception is not told)
  cone_r_top: -1.0          # [m]

camera:
  width: 720                # [px]
  height: 480               # [px]
  vfov: 1.0471975511965976  # [rad] vertical field of view (60 deg)
  hood_top: 0.3592          # [-] tan of the angle below the axis of the hood edge, centre column
  hood_curve: 0.061         # [-] hood edge curvature: y_n = hood_top + hood_curve * x_n^2
  encoding: rgb8            # rgb8 (TESSE) or bgr8
  edges: centre             # solids' edges: centre (pixel centre inside: GPU/TESSE), inclusive
                            #   (every pixel touched: half a pixel fatter), antialiased (4x4 samples)

# The RGB camera (left_cam, docs/rgb_camera.md): on the seg camera's mount, with its hood.
rgb_camera:
  width: 0                  # [px] 0 = the seg camera's
  height: 0                 # [px] 0 = the seg camera's
  vfov: 0.0                 # [rad] vertical field of view; 0 = the seg camera's
  lighting_seed: 0          # [-] 0-5 presets (bright: 0 5, dark: 3 4; sim/lighting.py), else random
  centre_line: auto         # auto (yellow for even lighting seeds, white for odd), white or yellow
  paint_wear: 0.25          # [-] fraction of the lane paint worn away (crosswalks: 0.4 of it)
  paint_contrast: 0.8       # [-] paint's contrast over the asphalt, 1 = fresh paint
  noise: 1.0                # [-] scale of the lighting's sensor noise; 0 = none
  jpeg_quality: 0           # [-] JPEG round trip at this quality (1-100); 0 = off
  solid_shadows: false      # true: buildings, rails and poles shade the ground too (harder)
  blur: 0.0                 # [px] Gaussian sigma of the lens's blur (0.5-1.5 a real camera's); 0 = none

vehicle:                    # how the stand-in runs the car (the car: robot.yaml vehicle:)
  command_timeout: 0.5      # [s] of sim time without /tesse/drive -> brake to a stop
  keep_last_command: false  # true: TESSE's way, the last command holds forever (no timeout)
  max_substep: 0.01         # [s] integration sub-step

# The topic names are the shared files' (params/params_tesse.yaml, params/topics.yaml), which
# sim.launch loads into the node's namespace (sim/simulator.py SHARED_TOPIC_KEYS); a node
# argument ros/<field>=... (e.g. ros/drive_topic=/elsewhere) still overrides one.
ros:
  world_frame: world
  base_frame: base_link_gt
  camera_frame: left_cam
  stamp_offset: 0.0         # [s] added to every header stamp (fault: -1.5 = clocks 1.5 s apart)
  encoding_label: ""        # encoding written into Images; "" = the true one (fault: bgr8 on rgb8 data)
