"""Imported first by the tools in scripts/: when one is run with a Python that lacks ROS or
the project's packages (a plain `python3 scripts/NAME.py` in a shell that never sourced the
workspace), a one-line hint replaces the ModuleNotFoundError traceback.

It only installs a sys.excepthook: nothing changes while the imports work. It sits beside the
scripts and, for the relays, in the workspace's lib/visual_servoing_tesse/ (CMakeLists.txt).
"""
import os
import sys

#: the modules a shell that sourced the workspace (and the project's .venv) provides
_PROVIDED = ("rospy", "rosgraph", "rospkg", "rostopic", "rosbag", "roslaunch", "genpy",
             "dynamic_reconfigure", "std_msgs", "sensor_msgs", "geometry_msgs", "nav_msgs",
             "ackermann_msgs", "visualization_msgs", "tf2_ros", "cv2", "numpy", "yaml",
             "matplotlib", "aiohttp", "visual_servoing_tesse")


def _hook(kind, exc, tb):
    name = (getattr(exc, "name", None) or "").split(".")[0]
    if isinstance(exc, ModuleNotFoundError) and name in _PROVIDED:
        script = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "this tool"
        print(f"{script}: No module named '{exc.name}' in {sys.executable}: run it in a shell "
              f"that sourced the workspace (source catkin_ws/devel/setup.bash, then rosrun "
              f"visual_servoing_tesse {script}), or as .venv/bin/python scripts/{script}",
              file=sys.stderr)
        sys.exit(1)
    _previous(kind, exc, tb)


_previous = sys.excepthook
sys.excepthook = _hook
