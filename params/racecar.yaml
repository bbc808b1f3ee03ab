# The real MIT RSS racecar (camera:=zed, docs/real_racecar.md): loaded into parking_controller
# over params_tesse.yaml by launch/parking_controller.launch racecar:=true (parking.launch and
# line_follower.launch set it with camera:=zed); drive_topic:= still overrides it.
drive_topic: /vesc/ackermann_cmd_mux/input/navigation   # ackermann_msgs/AckermannDriveStamped: its ackermann_cmd_mux's navigation input
