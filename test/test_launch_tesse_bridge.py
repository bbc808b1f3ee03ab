"""``sim:=tesse scene:=... bridge_args:=...`` reaches tesse_ros_bridge's launch file.

A fake ``tesse_ros_bridge`` package in a temp folder on ROS_PACKAGE_PATH declares the
public bridge's launch args (plus its ports, which the course's fork may take) and
records each as a param; ``roslaunch --dump-params`` / ``--nodes`` (offline, no master)
shows what every task launch file passes down. Skipped when the workspace is not built.
"""
import os
import subprocess

import pytest
import yaml

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")
TASK_LAUNCH_FILES = ["parking.launch", "line_follower.launch", "cone_detector.launch",
                     "homography_node.launch", "line_finder.launch"]
# The fake bridge's args: the public tesse_bridge.launch's, plus ports (not step_port: a
# name the bridge does not declare must fail loudly).
FAKE_ARGS = {"initial_scene": "2", "client_ip": "127.0.0.1", "self_ip": "127.0.0.1",
             "position_port": "9000", "metadata_port": "9001", "image_port": "9002",
             "udp_port": "9004", "width": "720", "height": "480", "vertical_fov": "60",
             "frame_rate": "20.0", "speedup_factor": "1", "use_sim_time": "true",
             "enable_collision": "false", "enable_step_mode": "false"}

pytestmark = pytest.mark.skipif(not os.path.isfile(SETUP),
                                reason=f"catkin workspace not built ({SETUP}): make build")


@pytest.fixture(scope="module")
def fake_bridge(tmp_path_factory):
    root = tmp_path_factory.mktemp("fake_ros_packages")
    pkg = root / "tesse_ros_bridge"
    (pkg / "launch").mkdir(parents=True)
    (pkg / "package.xml").write_text(
        '<?xml version="1.0"?>\n<package format="2">\n  <name>tesse_ros_bridge</name>\n'
        '  <version>0.0.0</version>\n  <description>test double</description>\n'
        '  <maintainer email="t@example.com">t</maintainer>\n  <license>MIT</license>\n'
        '  <buildtool_depend>catkin</buildtool_depend>\n</package>\n')
    args = "\n".join(f'  <arg name="{k}" default="{v}"/>' for k, v in FAKE_ARGS.items())
    params = "\n".join(f'    <param name="{k}" value="$(arg {k})"/>' for k in FAKE_ARGS)
    (pkg / "launch" / "tesse_bridge.launch").write_text(
        f'<launch>\n{args}\n  <node ns="tesse" name="tesse_ros_bridge" pkg="tesse_ros_bridge"'
        f' type="tesse_ros_node.py">\n{params}\n  </node>\n</launch>\n')
    return str(root)


def roslaunch(fake_root, *args):
    cmd = (f"source {SETUP} && export ROS_PACKAGE_PATH={fake_root}:$ROS_PACKAGE_PATH && "
           f"exec roslaunch " + " ".join(args))
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    return out.returncode, out.stdout, out.stderr


def bridge_params(fake_root, launch_file, *args):
    code, out, err = roslaunch(fake_root, "--dump-params", "visual_servoing_tesse",
                               launch_file, "sim:=tesse", *args)
    assert code == 0, err
    params = yaml.safe_load(out)
    prefix = "/tesse/tesse_ros_bridge/"
    return {k[len(prefix):]: v for k, v in params.items() if k.startswith(prefix)}


@pytest.mark.parametrize("launch_file", TASK_LAUNCH_FILES)
def test_default_scene_is_windridge_city(fake_bridge, launch_file):
    got = bridge_params(fake_bridge, launch_file)
    assert got["initial_scene"] == 1        # the course's launch files: 1 is Windridge City
    assert got["client_ip"] == "127.0.0.1"  # untouched: the bridge's own default


@pytest.mark.parametrize("launch_file", TASK_LAUNCH_FILES)
def test_scene_and_bridge_args_reach_the_bridge(fake_bridge, launch_file):
    got = bridge_params(fake_bridge, launch_file, "scene:=2",
                        'bridge_args:="client_ip=10.1.2.3 self_ip=10.1.2.4 image_port=9102"')
    assert got["initial_scene"] == 2
    assert got["client_ip"] == "10.1.2.3"
    assert got["self_ip"] == "10.1.2.4"
    assert got["image_port"] == 9102
    assert got["width"] == 720              # not given: the bridge's default


def test_every_forwarded_name(fake_bridge):
    values = {k: f"v_{k}" for k in FAKE_ARGS if k != "initial_scene"}
    bridge_args = " ".join(f"{k}={v}" for k, v in values.items())
    got = bridge_params(fake_bridge, "parking.launch", f'bridge_args:="{bridge_args}"')
    assert {k: got[k] for k in values} == values


def test_name_the_bridge_does_not_declare_fails(fake_bridge):
    # (--dump-params prints the error but exits 0; --nodes fails like a real launch)
    code, out, err = roslaunch(fake_bridge, "--nodes", "visual_servoing_tesse",
                               "parking.launch", "sim:=tesse", 'bridge_args:="step_port=9105"')
    assert code != 0
    assert "unused args [step_port]" in out + err


@pytest.mark.parametrize("bad", ["foo=1", "client_ip", "initial_scene=2"])
def test_unknown_bridge_arg_stops_the_launch(fake_bridge, bad):
    code, out, err = roslaunch(fake_bridge, "--nodes", "visual_servoing_tesse",
                               "parking.launch", "sim:=tesse", f'bridge_args:="{bad}"')
    assert code == 1, out + err
    assert err.strip().splitlines()[-1].startswith(
        f"launch argument bridge_args:={bad} is not one of: client_ip=..."), err
    assert "Traceback" not in out + err


def test_bad_scene_stops_the_launch(fake_bridge):
    code, out, err = roslaunch(fake_bridge, "--nodes", "visual_servoing_tesse",
                               "parking.launch", "sim:=tesse", "scene:=windridge")
    assert code == 1, out + err
    assert err.strip().splitlines()[-1] == ("launch argument scene:=windridge is not one of: "
                                            "a scene index (1 = Windridge City, 2 = test scene)")


def test_builtin_sim_ignores_the_bridge_args(fake_bridge):
    code, out, err = roslaunch(fake_bridge, "--nodes", "visual_servoing_tesse",
                               "parking.launch", "scene:=2", 'bridge_args:="client_ip=1.2.3.4"')
    assert code == 0, err
    nodes = out.split()
    assert "/tesse_sim" in nodes and "/tesse/tesse_ros_bridge" not in nodes
