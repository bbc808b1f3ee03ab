"""The browser dashboard: request validation, plot series, the camera overlay and the
aiohttp server (ROS-free), and ``ros.dashboard_link`` (the link to the controller over ROS).
The node is scripts/dashboard_node.py."""
