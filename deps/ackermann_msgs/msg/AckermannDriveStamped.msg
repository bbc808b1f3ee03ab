## Time stamped drive command for robots with Ackermann steering.
#  Same field text as the upstream ackermann_msgs/AckermannDriveStamped.

Header          header
AckermannDrive  drive
