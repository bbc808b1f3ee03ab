# parking_controller: parking on /relative_cone (mode parking) or chasing the lane
# lookahead point (mode line_follow; launch/line_follower.launch loads this file, then
# params/line_follower.yaml over it). One flat mapping: dynamic_reconfigure
# (cfg/Parking.cfg) updates the same names live. Every key is required. The car (wheelbase,
# steering, bumper, width) and the cone's base radius are the robot's: params/robot.yaml,
# which launch/parking_controller.launch loads into ~robot. The topics: params/params_tesse.yaml
# (drive_topic, odometry_topic) and params/topics.yaml (the target, the heartbeat of the
# mode's perception node, the error, the phase, ...), loaded into the node's namespace too.

# --- node wiring, rates, watchdogs
mode: parking                      # parking | line_follow
rate: 20.0                         # [Hz] drive commands from a rospy.Timer
image_timeout: 0.5                 # [s] no usable camera frame this long -> zero speed
target_timeout: 0.5                # [s] line follow: no lookahead point this long -> stop
odom_timeout: 0.5                  # [s] odometry older than this -> use raw measurements
measurement_latency: 0.05          # [s] image -> measurement delay assumed without a usable stamp
max_stamp_age: 0.5                 # [s] older stamps (or ones ahead of now) are not used
frame_id: base_link_gt             # header.frame_id of the drive command

# --- parking law (control/parking.py)
target_gap: 0.53                   # [m] cone centre ahead of the front bumper (0.46-0.61 ok)
max_speed: 2.0                     # [m/s] approach speed cap
reverse_speed: 1.0                 # [m/s] backing up / maneuvering
min_speed: 0.15                    # [m/s] floor of the approach speed (beats creeping)
k_speed: 0.8                       # [1/s] speed per metre of distance error
k_heading: 1.0                     # [1/m] bearing decays as exp(-k_heading * distance driven)
heading_slowdown: 0.5              # [-] speed cut at 90 deg bearing (linear in |bearing|)
steer_margin: 0.8                  # [-] fraction of the lock the plans assume
gap_tolerance: 0.01                # [m] parked when |range - goal| below ...
angle_tolerance: 0.026             # [rad] ... and |bearing| below (1.5 deg)
unpark_gap: 0.07                   # [m] parked until |distance error| exceeds ...
unpark_angle: 0.052                # [rad] ... or |bearing| exceeds (3 deg)
maneuver_margin: 0.8               # [m] back up until the forward plan aligns this far out
plan_step: 0.1                     # [m] path step of the forward plan
plan_horizon: 30.0                 # [m] longest forward plan
search_speed: 0.0                  # [m/s] no cone ever seen: 0 = stay stopped, >0 = circle
search_steer: 0.35                 # [rad] steering of the search circle

# --- line following (control/pure_pursuit.py)
line_speed: 2.0                    # [m/s] (line_follower.launch sets it from its speed arg)
min_lookahead: 1.0                 # [m] nearer lookahead points are rejected
curvature_slowdown: 0.0            # [m] speed = line_speed / (1 + this * |curvature|)
line_cross_track_gain: 0.2         # [1/m^2] curvature per metre off the seen line (toward it)

# --- cone tracker on odometry (control/tracker.py)
sigma_range: 0.05                  # [m] range noise std at 0 m
sigma_range_per_m2: 0.003          # [1/m] range noise std growth, * r^2
sigma_bearing: 0.01                # [rad] bearing noise std
process_noise: 0.0005              # [m^2/s] odometry drift allowance
gate_sigma: 5.0                    # [-] reject measurements beyond this many sigma ...
reset_after: 10                    # [-] ... and re-initialise after this many in a row
lost_timeout: 3.0                  # [s] forget the cone after this long unmeasured (then stop)
hidden_range: 4.6                  # [m] ... unless the perception is not ours (no heartbeat or
                                   #     no stamped target) and it is this near base_link_gt: kept
                                   #     (its base under the hood, 4.37 m + the base radius; a
                                   #     detector of ground contacts only sees it no more)

# --- safety envelope (control/safety.py): under every law, whatever the gains.
# The robot's facts (max_decel, reaction_time floor, top_speed, command_hold: robot.yaml's
# safety section; its car, cone and camera mount) are not keys here: a key of theirs in
# this file fails naming robot.yaml. min_clearance and camera_vfov may only be raised live.
# The cone's radius: robot.yaml's cone r_base (a larger one learned by homography_node
# widens the envelope).
min_clearance: 0.25                # [m] car footprint to the cone's surface, never less
max_cone_range: 100.0              # [m] cone measurements farther than this are absurd
camera_vfov: 1.0471975511965976    # [rad] vertical FOV assumed for the blind zone (TESSE: 60 deg):
                                   #       no cone known -> stop before its nearest visible ground
