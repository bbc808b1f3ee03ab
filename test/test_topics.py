"""Topic names are given once: params/params_tesse.yaml (the course's) + params/topics.yaml
(the package's), loaded by the launch files into every node that talks on topics.

* no node's own YAML names a topic; every node reads the names into one ``topics.Topics``
  (``topics.read_topics``), which has no defaults, so a missing shared file fails at
  start-up naming the key; an unknown key still fails;
* every topic literal appears in exactly one place among params/*.yaml, launch/*.launch,
  src/ and scripts/ (string literals in code via ``ast``, docstrings excluded; YAML values;
  launch-file attribute values);
* editing params_tesse.yaml's drive_topic moves the controller, the simulator, the teleop
  and the dashboard together (``roslaunch --dump-params`` on a copy of the package).
"""
import ast
import dataclasses
import glob
import os
import re
import shutil
import subprocess
import xml.etree.ElementTree as ET

import pytest

from visual_servoing_tesse import node_params, topics
from visual_servoing_tesse.config import PARAMS_DIR, ConfigError, load_yaml
from visual_servoing_tesse.control.params import controller_params
from visual_servoing_tesse.namespace import launch_namespace, private_tree
from visual_servoing_tesse.perception import load_perception_params

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")

#: strings that are topic names of the stack (the TESSE bridge's, the course's, ours)
TOPIC_PREFIXES = ("/tesse", "/relative_cone", "/parking", "/lane", "/line_", "/cone_",
                  "/homography_node", "/tesse_sim", "/zed", "/vesc", "/cone_detector",
                  "/line_finder")
#: node names (not topics) that share a prefix: the teleop and the dashboard yield to it
NODE_NAMES = {"/parking_controller"}
#: each node's own YAML (the files that must carry no topic name)
NODE_YAMLS = ("cone_detector.yaml", "homography.yaml", "line_finder.yaml", "parking.yaml",
              "line_follower.yaml", "sim.yaml")


def is_topic(value) -> bool:
    return isinstance(value, str) and value.startswith(TOPIC_PREFIXES) \
        and value not in NODE_NAMES


def yaml_strings(data, path=""):
    if isinstance(data, dict):
        for k, v in data.items():
            yield from yaml_strings(v, f"{path}{k}/")
    elif isinstance(data, list):
        for v in data:
            yield from yaml_strings(v, path)
    else:
        yield path.rstrip("/"), data


def docstring_nodes(tree):
    """The Constant nodes that are docstrings (module, class, function)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def topic_literals():
    """(where, literal) for every topic literal in the package's code, params and launch."""
    found = []
    for path in sorted(glob.glob(os.path.join(REPO, "params", "*.yaml"))):
        for key, value in yaml_strings(load_yaml(path)):
            if is_topic(value):
                found.append((f"{os.path.relpath(path, REPO)}:{key}", value))
    for path in sorted(glob.glob(os.path.join(REPO, "launch", "**", "*.launch"),
                                 recursive=True)):
        for el in ET.parse(path).iter():
            for attr, value in el.attrib.items():
                # plain values and the quoted strings inside $(eval ...)
                for s in [value] + re.findall(r"'([^']*)'", value):
                    if is_topic(s):
                        found.append((f"{os.path.relpath(path, REPO)}:<{el.tag} {attr}>", s))
    code = glob.glob(os.path.join(REPO, "src", "**", "*.py"), recursive=True) + \
        glob.glob(os.path.join(REPO, "scripts", "*.py"))
    for path in sorted(code):
        tree = ast.parse(open(path).read(), filename=path)
        docs = docstring_nodes(tree)
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and id(node) not in docs and is_topic(node.value):
                found.append((f"{os.path.relpath(path, REPO)}:{node.lineno}", node.value))
    return found


def test_every_topic_literal_is_given_once():
    seen = {}
    for where, literal in topic_literals():
        seen.setdefault(literal, []).append(where)
    twice = {lit: places for lit, places in seen.items() if len(places) > 1}
    assert not twice, f"topic names given more than once: {twice}"
    # the finder finds: the shared files' names are all seen, each in its file
    for key, value in dataclasses.asdict(topics.load_topics()).items():
        if key != "lane_semantic_label":
            where = seen[value][0]
            assert where.startswith(("params/params_tesse.yaml", "params/topics.yaml")), where


def test_the_finder_sees_literals_in_code_and_skips_docstrings(tmp_path):
    src = 'def f():\n    """/tesse/drive in a docstring"""\n    return "/tesse/drive"\n'
    tree = ast.parse(src)
    docs = docstring_nodes(tree)
    hits = [n.value for n in ast.walk(tree)
            if isinstance(n, ast.Constant) and id(n) not in docs and is_topic(n.value)]
    assert hits == ["/tesse/drive"]


def test_shared_files_and_loader():
    t = topics.load_topics()
    assert set(load_yaml(topics.COURSE_YAML)) == set(topics.COURSE_KEYS)
    assert len(topics.COURSE_KEYS) == 9     # the depth camera's two included
    assert set(load_yaml(topics.TOPICS_YAML)) == set(topics.TOPIC_KEYS)
    assert t.drive_topic == "/tesse/drive" and t.cone_px_topic == "/relative_cone_px"
    assert t.cone_heartbeat_topic == "/cone_detector/heartbeat"
    assert t.phase_topic == "/parking_controller/phase"
    assert topics.load_topics(drive_topic="/x").drive_topic == "/x"
    with pytest.raises(ConfigError, match="unknown topic key"):
        topics.load_topics(drive_topik="/x")
    with pytest.raises(dataclasses.FrozenInstanceError):
        t.drive_topic = "/y"


def test_loader_names_a_missing_key(tmp_path):
    shutil.copy(topics.COURSE_YAML, tmp_path / "params_tesse.yaml")
    own = load_yaml(topics.TOPICS_YAML)
    del own["cone_px_topic"]
    (tmp_path / "topics.yaml").write_text("".join(f"{k}: {v}\n" for k, v in own.items()))
    with pytest.raises(ConfigError, match="missing required parameter 'cone_px_topic'"):
        topics.load_topics(str(tmp_path))
    os.remove(tmp_path / "topics.yaml")
    with pytest.raises(ConfigError, match="topics.yaml"):
        topics.load_topics(str(tmp_path))


@pytest.mark.parametrize("name", NODE_YAMLS)
def test_node_yamls_carry_no_topic_names(name):
    data = load_yaml(os.path.join(PARAMS_DIR, name))
    for key, value in yaml_strings(data):
        assert not (isinstance(value, str) and value.startswith("/")), f"{name}: {key}"
        assert key.split("/")[-1] not in topics.SHARED_KEYS, f"{name}: {key}"
        assert not key.endswith("_topic") or name == "sim.yaml", f"{name}: {key}"


#: node params class -> its YAML
PERCEPTION = [(node_params.ConeDetectorNodeParams, "cone_detector.yaml"),
              (node_params.HomographyNodeParams, "homography.yaml"),
              (node_params.LineFinderNodeParams, "line_finder.yaml")]


def namespace(yaml_name, **params):
    """A node's namespace as its launch file fills it (the package's params)."""
    return launch_namespace(yaml_name, params_dir=PARAMS_DIR, csv_path="", **params)


def test_topic_names_are_declared_once():
    """One dataclass holds the topic names (``topics.Topics``): no node's params class
    re-declares one."""
    from visual_servoing_tesse.control.params import NodeParams
    from visual_servoing_tesse.sim.simulator import RosParams
    for cls in [c for c, _ in PERCEPTION] + [NodeParams, RosParams]:
        own = [f.name for f in dataclasses.fields(cls) if f.name.endswith("_topic")]
        assert not own, f"{cls.__name__} re-declares {own}"


@pytest.mark.parametrize("cls, name", PERCEPTION)
def test_perception_topics_are_required_and_shared(cls, name):
    """No topic default: every shared key is read into ``topics``, leaving one out fails."""
    ns = namespace(name)
    p = node_params.read_node_params(cls, ns)
    assert p.topics == topics.load_topics()
    for key in topics.SHARED_KEYS:
        short = {k: v for k, v in ns.items() if k != key}
        with pytest.raises(ConfigError, match=f"missing required parameter '{key}'"):
            node_params.read_node_params(cls, short)
    moved = node_params.read_node_params(cls, {**ns, "cone_px_topic": "/x"})   # a <param>
    assert moved.topics.cone_px_topic == "/x"
    with pytest.raises(ConfigError, match=r"unknown parameter\(s\) \['cone_px_topc'\]"):
        node_params.read_node_params(cls, {**ns, "cone_px_topc": "/x"})


def test_camera_file_picks_the_topic_pair():
    t = topics.load_topics()
    seg, rgb = load_perception_params(camera="seg"), load_perception_params(camera="rgb")
    for p in (seg.cone_detector, seg.line_finder):
        assert (p.image_topic, p.camera_info_topic) == (t.seg_cam_topic, t.seg_cam_info_topic)
    for p in (rgb.cone_detector, rgb.line_finder):
        assert (p.image_topic, p.camera_info_topic) == (t.rgb_cam_topic, t.rgb_cam_info_topic)
    assert rgb.homography.camera_info_topic == t.rgb_cam_info_topic
    zed = load_perception_params(camera="zed").cone_detector
    assert zed.image_topic.startswith("/zed/")          # the ZED file sets the course key
    ns = namespace("cone_detector.yaml", camera_topics="ir")
    with pytest.raises(ConfigError, match="camera_topics must be one of"):
        node_params.read_node_params(node_params.ConeDetectorNodeParams, ns)


def test_controller_topics_and_heartbeat_by_mode():
    t = topics.load_topics()
    park = controller_params(launch_namespace("parking.yaml", params_dir=PARAMS_DIR)).node
    line = controller_params(launch_namespace("parking.yaml", "line_follower.yaml",
                                              params_dir=PARAMS_DIR)).node
    assert park.topics == line.topics == t
    assert park.heartbeat_topic == t.cone_heartbeat_topic
    assert line.heartbeat_topic == t.lane_heartbeat_topic
    assert park.target_topic == line.target_topic == t.cone_stamped_topic
    assert park.error_topic == t.parking_error_topic
    assert park.command_topic == t.drive_topic
    assert dataclasses.replace(park, drive_watchdog=True).command_topic == \
        t.controller_drive_topic
    data = launch_namespace("parking.yaml", params_dir=PARAMS_DIR)
    short = {k: v for k, v in data.items() if k != "cone_stamped_topic"}
    with pytest.raises(ConfigError, match="missing required parameter 'cone_stamped_topic'"):
        controller_params(short)
    offline = controller_params(short, topics=False)     # offline: no topic names at all
    assert offline.node.topics is None
    with pytest.raises(ConfigError, match=r"unknown parameter\(s\) \['heartbeat_topic'\]"):
        controller_params({**data, "heartbeat_topic": "/x"})


def test_sim_topics_come_from_the_shared_files():
    """The simulator reads the same Topics; ``ros/<topic key>=...`` moves one (a fault)."""
    from visual_servoing_tesse.sim.node_params import read_sim_params
    ns = launch_namespace("sim.yaml", params_dir=PARAMS_DIR)
    assert read_sim_params(ns, [])["topics"] == topics.load_topics()
    moved = read_sim_params(ns, ["ros/seg_cam_info_topic=/nowhere"])
    assert moved["topics"].seg_cam_info_topic == "/nowhere"
    with pytest.raises(ConfigError, match="camera_info_topic"):
        read_sim_params(ns, ["ros/camera_info_topic=/nowhere"])
    short = {k: v for k, v in ns.items() if k != "rtf_topic"}
    with pytest.raises(ConfigError, match="missing required parameter 'rtf_topic'"):
        read_sim_params(short, [])


def dump_params(package_dir, launch_file, *args):
    """``roslaunch --dump-params`` of ``package_dir``'s launch file, $(find) resolving to it."""
    import yaml
    env = f"CMAKE_PREFIX_PATH=/opt/ros/noetic ROS_PACKAGE_PATH={os.path.dirname(package_dir)}" \
          f":/opt/ros/noetic/share"
    cmd = (f"source {SETUP} && {env} exec roslaunch --dump-params "
           f"{os.path.join(package_dir, 'launch', launch_file)} " + " ".join(args))
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return yaml.safe_load(out.stdout)


@pytest.mark.skipif(not os.path.isfile(SETUP), reason=f"catkin workspace not built ({SETUP})")
def test_course_drive_topic_moves_controller_sim_teleop_dashboard(tmp_path):
    """A user edits params_tesse.yaml's drive_topic: every node on the drive topic follows."""
    pkg = tmp_path / "visual_servoing_tesse"
    pkg.mkdir()
    shutil.copy(os.path.join(REPO, "package.xml"), pkg)
    for d in ("launch", "params"):
        shutil.copytree(os.path.join(REPO, d), pkg / d)
    course = (pkg / "params" / "params_tesse.yaml").read_text()
    assert "drive_topic: /tesse/drive\n" in course
    (pkg / "params" / "params_tesse.yaml").write_text(
        course.replace("drive_topic: /tesse/drive\n", "drive_topic: /my_car/drive\n"))
    for launch_file in ("parking.launch", "line_follower.launch"):
        p = dump_params(str(pkg), launch_file)
        assert p["/parking_controller/drive_topic"] == "/my_car/drive", launch_file
        assert p["/drive_watchdog/drive_topic"] == "/my_car/drive", launch_file
        assert p["/tesse_sim/drive_topic"] == "/my_car/drive", launch_file
    p = dump_params(str(pkg), "teleop.launch")
    assert p["/teleop/drive_topic"] == "/my_car/drive"
    p = dump_params(str(pkg), "dashboard.launch")
    assert p["/dashboard/drive_topic"] == "/my_car/drive"
    # and the nodes' readers take it from there
    p = dump_params(str(pkg), "parking.launch")

    def ns(node):
        return private_tree(p, node)
    ctrl = ns("parking_controller")
    assert controller_params(ctrl, ignore=("enabled",)).node.topics.drive_topic == \
        "/my_car/drive"
    assert topics.read_topics(ns("tesse_sim")).drive_topic == "/my_car/drive"
