"""visual_servoing_tesse: ROS-free core of the Vision-in-TESSE lab.

Vision, geometry, control, simulation and evaluation live here and import
only numpy, OpenCV and yaml. The ROS nodes in ``src/*.py`` and ``scripts/``
are thin wrappers around these modules.
"""
