# The drive watchdog (src/drive_watchdog.py, control/drive_gate.py): between the controller's
# output (topics.yaml controller_drive_topic) and the vehicle's drive topic (params_tesse.yaml
# drive_topic, or racecar.yaml's). Its timeout is not here: it is the robot's fact
# params/robot.yaml safety.command_hold (no command acts longer). Nothing here switches it off.
rate: 50.0            # [Hz] how often the timeout is checked (zero goes out <= 1/rate late)
release_after: 0.5    # [s] zeros this long with no command at all, then the drive topic is
                      #     released (unregistered at the master) so a teleop or the
                      #     dashboard may drive
