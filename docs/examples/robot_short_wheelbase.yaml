# An example robot for scripts/tune.py --robot-file (docs/tuning.md): params/robot.yaml with a
# shorter wheelbase (2.0 m) and weaker brakes (the car 5 m/s^2, the envelope plans with 2.5).
# The robot, once: the car, its cameras' mounts and the cone the stack expects.
# Read by robot.py (load_robot) into VehicleParams, CameraMount and ConeDims, and used by
# the simulator (tesse_sim), the perception nodes (homography_node, line_finder: the
# camera mount and the cone prior), the controller and its safety envelope
# (parking_controller), the evaluation (the bumper of the parking criteria) and the
# tests. The launch files load this file into the private namespace ~robot of each node
# that needs it. Every key is required; units SI, angles in radians.
vehicle:
  wheelbase: 2.0                  # [m] (params/robot.yaml: 2.7)
  cg_to_rear: 1.0                 # [m] base_link_gt (the body centre) ahead of the rear axle
  max_steer: 0.6981317007977318   # [rad] 2*pi/9 (40 deg) front wheel lock, positive = left
  max_steer_rate: 3.0             # [rad/s] how fast the wheels turn
  max_accel: 4.0                  # [m/s^2]
  max_decel: 5.0                  # [m/s^2] full braking (params/robot.yaml: 8)
  max_speed: 15.0                 # [m/s] forward
  max_reverse_speed: 5.0          # [m/s]
  bumper_offset: 2.2              # [m] front bumper ahead of base_link_gt (the rear as far behind)
  half_width: 0.95                # [m] half the car's width (the footprint)

cameras:                          # mounts in base_link_gt, level, looking straight ahead
  seg_cam:                        # TESSE's segmentation camera (the course's handout)
    x: 1.50                       # [m] forward
    y: 0.05                       # [m] left
    z: 1.03                       # [m] above the ground
  left_cam:                       # TESSE's left RGB camera (camera:=rgb): the seg camera's mount
    x: 1.50                       # [m] forward
    y: 0.05                       # [m] left
    z: 1.03                       # [m] above the ground
  zed:                            # the real racecar's ZED, left lens (camera:=zed, docs/real_racecar.md)
    # ASSUMED, not measured: the MIT RSS racecar (1/10 scale) carries the ZED on the front of
    # its top plate, looking level; base_link = the rear axle's centre on the ground. The left
    # lens (the color image's) is half the 12 cm stereo baseline left of the body's centre.
    # Measure yours: the homography is only as good as these three numbers. The vehicle
    # section above is TESSE's car: the real racecar needs its own robot file.
    x: 0.30                       # [m] forward of base_link
    y: 0.06                       # [m] left
    z: 0.16                       # [m] lens above the ground

cone:                             # the 28-inch traffic cone: perception's prior (its size is
  height: 0.71                    # [m]   learned from full views); the simulator draws it
  r_base: 0.18                    # [m]   unless told otherwise (sim.yaml cone_*)
  r_top: 0.04                     # [m]

safety:                           # what the safety envelope and the drive watchdog count on:
  # facts of the robot and its drive interface, measured, not tuned; nothing overrides them
  max_decel: 2.5                  # [m/s^2] braking the envelope plans with (params/robot.yaml: 4)
  reaction_time: 0.15             # [s] floor of the envelope's reaction time (a larger one
                                  #     measured at run time is used instead)
  top_speed: 10.0                 # [m/s] no command beyond this, forward or back
  command_hold: 0.2               # [s] the drive watchdog's timeout: no command acts longer
