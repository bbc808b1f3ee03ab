# The course's message (field text unchanged: the md5 sum, 4810d4b49fe73bd2860279ae911c9e0e,
# must match other teams' nodes). parking_controller publishes it on /parking_error every
# control tick, in both of its modes, with one meaning per field [m]:
#
#   T = (x, y)  the target in base_link_gt (x forward, y left): the cone's centre when
#               parking (mode parking), the lookahead point on the lane line when line
#               following (mode line_follow)
#   G = (d, 0)  where the law wants T, straight ahead: d = target_gap + bumper_offset
#               (2.73 m) when parking, d = hypot(x, y) (the point's own distance) when
#               line following
#
# x_error = x - d          + = target too far, - = too close (line following: <= 0)
# y_error = y              + = target left of the car's axis (what the steering removes)
# distance_error = sqrt(x_error^2 + y_error^2) >= 0, the distance from G to T: 0 = parked
#                  at the target gap facing the cone / heading straight at the lookahead
float32 x_error
float32 y_error
float32 distance_error
