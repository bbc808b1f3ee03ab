"""The core is ROS-free: only the ``ros/`` subpackage imports rospy, the ROS client
libraries or message classes (at module level or inside a function); every other module
under src/visual_servoing_tesse/ runs with no ROS installed. The node scripts (src/*.py,
scripts/) are the other side of the boundary and are not checked."""
import ast
import os

from paths import REPO

PACKAGE = os.path.join(REPO, "src", "visual_servoing_tesse")

#: the boundary subpackage (below src/visual_servoing_tesse/)
BOUNDARY = "ros/"

ROS_TOP = {"rospy", "rosgraph", "rosnode", "rospkg", "roslaunch", "rosbag", "genpy",
           "dynamic_reconfigure", "tf", "tf2_ros", "message_filters"}


def ros_imports(path: str, module: str) -> list:
    """The ROS imports in one file: (line, what)."""
    tree = ast.parse(open(path).read(), path)
    package = module.rsplit("/", 1)[0].replace("/", ".") if "/" in module else ""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:      # relative: resolve against visual_servoing_tesse[.sub]
                parts = ["visual_servoing_tesse"] + [p for p in package.split(".") if p]
                parts = parts[:len(parts) - (node.level - 1)]
                base = ".".join(parts + ([base] if base else []))
            names = [base] + [f"{base}.{a.name}" for a in node.names]
        else:
            continue
        for name in names:
            top = name.split(".")[0]
            if top in ROS_TOP or top.endswith("_msgs") or name.startswith(
                    ("visual_servoing_tesse.msg", "visual_servoing_tesse.cfg")):
                found.append((node.lineno, name))
                break
    return found


def offenders() -> dict:
    out = {}
    for root, _dirs, files in os.walk(PACKAGE):
        for f in files:
            if not f.endswith(".py"):
                continue
            path = os.path.join(root, f)
            module = os.path.relpath(path, PACKAGE).replace(os.sep, "/")
            if module.startswith(BOUNDARY):
                continue
            found = ros_imports(path, module)
            if found:
                out[module] = found
    return out


def test_only_the_ros_subpackage_imports_ros():
    assert offenders() == {}, "ROS imports outside the ros/ subpackage"


def test_the_check_sees_lazy_and_relative_imports(tmp_path):
    f = tmp_path / "m.py"
    f.write_text("def g():\n    import rospy\n    from ..msg import ConeObservation\n"
                 "from std_msgs.msg import Header\nimport numpy\n")
    assert sorted(w for _, w in ros_imports(str(f), "control/m.py")) == [
        "rospy", "std_msgs.msg", "visual_servoing_tesse.msg"]

def test_the_boundary_holds_the_ros_modules():
    """The subpackage is where the ROS code is: most of its modules import ROS themselves."""
    folder = os.path.join(PACKAGE, BOUNDARY)
    modules = [f for f in os.listdir(folder) if f.endswith(".py") and f != "__init__.py"]
    importing = [f for f in modules if ros_imports(os.path.join(folder, f), BOUNDARY + f)]
    assert len(modules) >= 6 and len(importing) >= 5, (modules, importing)
