# parking_controller in line-following mode: loaded over params/parking.yaml by
# launch/line_follower.launch (which also sets line_speed from its speed:= arg and the
# homography node's lookahead_distance from the speed).
mode: line_follow
line_speed: 2.0                    # [m/s] default; the launch file's speed arg overrides it
min_lookahead: 2.0                 # [m] nearer lookahead points are rejected
curvature_slowdown: 0.0            # [m] speed = line_speed / (1 + this * |curvature|)
line_cross_track_gain: 0.2         # [1/m^2] curvature per metre off the seen line (toward it)
target_timeout: 0.5                # [s] no lookahead point this long -> stop
