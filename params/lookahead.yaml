# The lookahead law of line following: lookahead = lookahead_base + lookahead_per_speed * speed
# (5 m at 2 m/s, 6 m at 4 m/s). launch/line_follower.launch takes its lookahead_base and
# lookahead_per_speed arg defaults from this file and gives the result to homography_node
# (lookahead_distance) and line_finder (finder/tangent_at_m); the offline evaluation reads
# this file too (evaluation/scenarios.py lookahead_law).
lookahead_base: 4.0        # [m] lookahead at standstill
lookahead_per_speed: 0.5   # [s] lookahead added per m/s of line speed
