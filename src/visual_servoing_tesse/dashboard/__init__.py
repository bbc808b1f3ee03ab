"""The browser dashboard, ROS-free: its params, the state model and the page's JSON, the
camera overlay, request validation, plot series and the aiohttp server. Its ROS side is
``ros/dashboard_*.py`` and the node scripts/dashboard_node.py."""
