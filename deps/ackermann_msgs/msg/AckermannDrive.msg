## Driving command for a car-like vehicle using Ackermann steering.
#  Same field text as the upstream ackermann_msgs/AckermannDrive.

# Desired virtual angle (radians), positive left.
float32 steering_angle

# Desired rate of change (radians/s); zero means change as quickly as possible.
float32 steering_angle_velocity

# Desired forward speed (m/s).
float32 speed

# Desired acceleration (m/s^2); zero means change as quickly as possible.
float32 acceleration

# Desired jerk (m/s^3).
float32 jerk
