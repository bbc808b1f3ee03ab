"""The browser dashboard's ROS-free parts: request validation, plot series, the camera
overlay and the aiohttp server. The ROS side is scripts/dashboard_node.py."""
