"""visual_servoing_tesse: ROS-free core of the Vision-in-TESSE lab.

Vision, geometry, control, simulation and evaluation live here and import
only numpy, OpenCV and yaml. The ROS nodes in ``src/*.py`` and ``scripts/``
are thin wrappers around these modules.
"""

# Let generated code in a catkin devel space (visual_servoing_tesse.msg) join this package
# even when this source folder comes first on sys.path.
__path__ = __import__("pkgutil").extend_path(__path__, __name__)
