"""The one boundary to ROS: every module of the package that imports rospy or a message class.

``node`` (what the nodes share about rospy), ``msgs`` (message builders), ``image``
(Image / CompressedImage <-> ndarray), ``sim_messages`` (the simulator node's messages),
``dashboard_clock`` and ``dashboard_link`` (the dashboard's clock and controller link).
"""
