"""The one boundary to ROS: every module of the package that imports rospy or a message class.

``node`` (what the nodes share about rospy), ``msgs`` (message builders), ``image``
(Image / CompressedImage <-> ndarray), ``sim_messages`` (the simulator node's messages) and
the dashboard's ROS side, ``dashboard_*`` (camera, clock, link, plots, scene, teleop, web).
docs/architecture.md has the wiring.
"""
