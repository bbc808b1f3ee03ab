"""Start-up failures: every node, given a bad param or mapping CSV, exits non-zero at once
with one message naming the key or file, and no Python traceback.

Runs the real node scripts (the devel-space relays, as roslaunch would) against a
rosmaster this module starts on a free port; each case loads the node's private
namespace the way its launch file does, then breaks one thing. Skipped when the
workspace is not built.
"""
import os
import subprocess
import time

import pytest
import ros_helpers

from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.namespace import launch_namespace

from paths import REPO
DEVEL = os.path.join(REPO, "catkin_ws", "devel")
SETUP = os.path.join(DEVEL, "setup.bash")
RELAYS = os.path.join(DEVEL, "lib", "visual_servoing_tesse")
CSV = os.path.join(PARAMS_DIR, "tesse_labels.csv")
EXIT_TIMEOUT = 60.0   # [s] a node that has not exited by then hangs instead of failing fast

pytestmark = pytest.mark.skipif(not os.path.isfile(SETUP) or not os.path.isdir(RELAYS),
                                reason=f"catkin workspace not built ({SETUP}): make build")


def sourced(command: str) -> list:
    return ros_helpers.sourced(SETUP, command)


@pytest.fixture(scope="module")
def master():
    with ros_helpers.own_rosmaster(SETUP) as (proxy, _uri, env):
        yield proxy, env


def perception(node_yaml):
    """What the perception launch files load (``namespace.launch_namespace``), csv_path."""
    return launch_namespace(node_yaml, params_dir=PARAMS_DIR, csv_path=CSV)


def controller():
    """What parking_controller.launch loads into parking_controller."""
    return launch_namespace("parking.yaml", params_dir=PARAMS_DIR)


def watchdog():
    """What parking_controller.launch loads into drive_watchdog."""
    return launch_namespace("drive_watchdog.yaml", params_dir=PARAMS_DIR)


def malformed_csv(tmp):
    path = os.path.join(tmp, "labels.csv")
    with open(path, "w") as handle:
        handle.write("model,194,253\n")
    return path


def binary_csv(tmp):
    path = os.path.join(tmp, "labels.csv")
    with open(path, "wb") as handle:
        handle.write(b"\xff\xfe\x00m\x00o\x00d\x00e\x00l\x00,\x001")
    return path


def drop(key):
    def change(ns, _tmp):
        del ns[key]
    return change


def put(path, value):
    """Set ns[a][b] for path 'a/b'; a callable value gets the temp dir and returns it."""
    def change(ns, tmp):
        *parents, key = path.split("/")
        d = ns
        for p in parents:
            d = d.setdefault(p, {})
        d[key] = value(tmp) if callable(value) else value
    return change


SIM = lambda: launch_namespace("sim.yaml", params_dir=PARAMS_DIR)   # noqa: E731  (sections: sim,
#                                                  camera, vehicle, ros; robot.yaml in robot)

# (node script, base namespace, change, what the message must name)
CASES = {
    "cone_detector/missing_csv": ("cone_detector.py", lambda: perception("cone_detector.yaml"),
                                  put("csv_path", "/nonexistent/labels.csv"),
                                  "/nonexistent/labels.csv"),
    "cone_detector/malformed_csv": ("cone_detector.py", lambda: perception("cone_detector.yaml"),
                                    put("csv_path", malformed_csv), "labels.csv:1: expected"),
    "cone_detector/binary_csv": ("cone_detector.py", lambda: perception("cone_detector.yaml"),
                                 put("csv_path", binary_csv), "labels.csv' is unreadable"),
    "cone_detector/unknown_label": ("cone_detector.py", lambda: perception("cone_detector.yaml"),
                                    put("cone_label", "orange_cone"),
                                    "label 'orange_cone' is not in the mapping"),
    "cone_detector/missing_key": ("cone_detector.py", lambda: perception("cone_detector.yaml"),
                                  drop("seg_cam_topic"),
                                  "missing required parameter 'seg_cam_topic'"),
    "cone_detector/misspelled_key": ("cone_detector.py",
                                     lambda: perception("cone_detector.yaml"),
                                     put("detector/colour_tolerance", 3), "colour_tolerance"),
    "homography_node/negative_distance": ("homography_node.py",
                                          lambda: perception("homography.yaml"),
                                          put("lookahead_distance", -6.0),
                                          "'lookahead_distance' = -6.0"),
    "homography_node/cone_top_wider_than_base": ("homography_node.py",
                                                 lambda: perception("homography.yaml"),
                                                 put("robot/cone/r_top", 0.5),
                                                 "robot/cone: r_top = 0.5 m must not exceed"),
    "homography_node/no_robot": ("homography_node.py", lambda: perception("homography.yaml"),
                                 drop("robot"), "robot: missing (params/robot.yaml"),
    "line_finder/unknown_label": ("line_finder.py", lambda: perception("line_finder.yaml"),
                                  put("lane_semantic_label", "Decal_Road_Border_left"),
                                  "label 'Decal_Road_Border_left' is not in the mapping"),
    "line_finder/misspelled_key": ("line_finder.py", lambda: perception("line_finder.yaml"),
                                   put("finder/tangent_at", 6.0), "tangent_at"),
    "parking_controller/zero_wheelbase": ("parking_controller.py", controller,
                                          put("robot/vehicle/wheelbase", 0.0),
                                          "robot/vehicle: 'wheelbase' = 0.0"),
    "parking_controller/no_robot": ("parking_controller.py", controller, drop("robot"),
                                    "missing 'robot' (params/robot.yaml"),
    "parking_controller/a_robot_fact_in_its_yaml": ("parking_controller.py", controller,
                                                    put("bumper_offset", 2.0),
                                                    "['bumper_offset']: the robot's"),
    "parking_controller/negative_gap": ("parking_controller.py", controller,
                                        put("target_gap", -0.5), "'target_gap' = -0.5"),
    "parking_controller/missing_key": ("parking_controller.py", controller,
                                       drop("image_timeout"),
                                       "missing required parameter 'image_timeout'"),
    "parking_controller/misspelled_key": ("parking_controller.py", controller,
                                          put("max_sped", 2.0), "max_sped"),
    "drive_watchdog/an_off_switch": ("drive_watchdog.py", watchdog, put("timeout", 0.0),
                                     "unknown parameter(s) ['timeout']"),
    "drive_watchdog/no_robot": ("drive_watchdog.py", watchdog, drop("robot"),
                                "missing 'robot' (params/robot.yaml"),
    "tesse_sim/zero_wheelbase": ("tesse_sim_node.py", SIM, put("robot/vehicle/wheelbase", 0.0),
                                 "robot/vehicle: 'wheelbase' = 0.0"),
    "tesse_sim/no_robot": ("tesse_sim_node.py", SIM, drop("robot"), "~robot: missing"),
    "tesse_sim/missing_csv": ("tesse_sim_node.py", SIM, put("sim/csv_path", "/nonexistent.csv"),
                              "/nonexistent.csv"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_bad_start_exits_naming_the_problem(master, tmp_path, case):
    proxy, env = master
    script, base, change, needle = CASES[case]
    name = "/" + case.replace("/", "__")
    ns = base()
    change(ns, str(tmp_path))
    proxy.setParam("/pytest", name, ns)
    relay = os.path.join(RELAYS, script)
    t0 = time.time()
    try:
        out = subprocess.run(sourced(f"{relay} __name:={name.strip('/')}"), env=env,
                             capture_output=True, text=True, timeout=EXIT_TIMEOUT)
    except subprocess.TimeoutExpired:
        pytest.fail(f"{script} did not exit within {EXIT_TIMEOUT} s of a bad start ({case})")
    finally:
        proxy.deleteParam("/pytest", name)
    text = out.stdout + out.stderr
    print(f"{case}: exit {out.returncode} after {time.time() - t0:.1f} s: {text.strip()}")
    assert out.returncode != 0, text
    assert needle in text, text
    assert "Traceback" not in text, text
