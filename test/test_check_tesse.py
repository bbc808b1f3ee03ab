"""check_tesse.py against the built-in simulator: healthy (exit 0, every line ok) and each
fault of a real TESSE setup injected through the simulator's knobs, one at a time (the
fault's line names it, no other line changes).

Each case starts ``roslaunch -p PORT visual_servoing_tesse sim.launch ...`` on a free port
(its own master), waits for the seg image to be published, runs the devel-space relay of
scripts/check_tesse.py, and stops the launch. Skipped when the workspace is not built.
"""
import os
import re
import signal
import subprocess
import time
import xmlrpc.client

import pytest
from ros_helpers import free_port

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")
DOCTOR = os.path.join(REPO, "catkin_ws", "devel", "lib", "visual_servoing_tesse",
                      "check_tesse.py")
IMAGE = "/tesse/seg_cam/rgb/image_raw"
COURSE_CSV = os.path.join(REPO, "..", "shared", "reference",
                          "tesse_windridge_city_scene_segmentation_mapping.csv")
UP_TIMEOUT = 60.0      # [s] for the simulator to publish (a loaded CI machine)
ARGS = "--timeout 4 --duration 1.5"
LINE = re.compile(r"^(ok|warning|problem)\s+([^:]+): (.*)$")
ALL_CHECKS = {"ROS master", "image topic", "image rate", "seg image encoding", "channel order",
              "cone label", "lane label", "camera_info topic", "camera_info K", "camera_info size",
              "odom topic", "odom rate", "clock", "clock skew", "tf world", "tf camera",
              "drive"}

pytestmark = pytest.mark.skipif(not os.path.isfile(DOCTOR),
                                reason=f"catkin workspace not built ({DOCTOR}): make build")


def ros_env(port: int) -> dict:
    env = dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{port}/",
               ROS_HOSTNAME="127.0.0.1")
    env.pop("ROS_IP", None)
    return env


def doctor(env, args=ARGS, timeout=90.0):
    cmd = f"source {SETUP} && exec {DOCTOR} {args}"
    out = subprocess.run(["bash", "-c", cmd], env=env, capture_output=True, text=True,
                         timeout=timeout)
    return out.returncode, out.stdout + out.stderr


def lines(text: str) -> dict:
    """check name -> (status, message) of every check line."""
    found = {}
    for line in text.splitlines():
        m = LINE.match(line)
        if m:
            found[m.group(2)] = (m.group(1), m.group(3))
    return found


def run_against_sim(launch_args: str, doctor_args=(ARGS,)):
    """[(exit code, output, lines)] of check_tesse.py with each of ``doctor_args``, against
    one simulator started with ``launch_args``."""
    port = free_port()
    env = ros_env(port)
    cmd = f"source {SETUP} && exec roslaunch -p {port} visual_servoing_tesse sim.launch " \
          f"{launch_args}"
    proc = subprocess.Popen(["bash", "-c", cmd], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        master = xmlrpc.client.ServerProxy(env["ROS_MASTER_URI"])
        deadline = time.time() + UP_TIMEOUT
        while True:
            try:
                _, _, state = master.getSystemState("/pytest")
                if any(topic == IMAGE and nodes for topic, nodes in state[0]):
                    break
            except OSError:
                pass
            if time.time() > deadline or proc.poll() is not None:
                pytest.fail(f"simulator did not come up ({launch_args})")
            time.sleep(0.2)
        time.sleep(1.0)    # a few images, tf and /clock
        results = [doctor(env, args) for args in doctor_args]
    finally:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(20.0)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    out = []
    for args, (code, text) in zip(doctor_args, results):
        print(f"--- check_tesse.py {args} with sim.launch {launch_args} (exit {code})\n{text}")
        assert "Traceback" not in text
        out.append((code, text, lines(text)))
    return out


# fault name -> (sim.launch args, expected exit, {check: (status, text the line names)})
FAULTS = {
    "missing camera_info": ('sim_args:="ros/seg_cam_info_topic=/nowhere"', 1,
                            {"camera_info topic": ("problem", "/tesse/seg_cam/camera_info: no "
                                             "publisher; published sensor_msgs/CameraInfo "
                                             "topics: /nowhere")}),
    "mislabelled encoding": ('sim_args:="ros/encoding_label=bgr8"', 0,
                             {"channel order": ("warning", "labelled bgr8 but their data "
                                                "is rgb8")}),
    # receipt - stamp: 1.5 s plus the delivery delay of the messages, minus that of /clock
    # (a loaded machine: tenths of a second), within the tool's own 0.3 s threshold
    "clock skew": ('sim_args:="ros/stamp_offset=-1.5"', 0,
                   {"clock skew": ("warning", re.compile(
                       r"images and odom are 1\.[2-8] s behind this node's clock"))}),
    "no drive subscriber": ('sim_args:="ros/drive_topic=/elsewhere"', 1,
                            {"drive": ("problem", "nobody subscribes /tesse/drive")}),
    "no cone in view": ("track:=line_follower_flat", 0,
                        {"cone label": ("warning", "'model' (194, 253, 94) is not in view")}),
}


def assert_all_ok(code, text, found):
    assert code == 0, text
    assert set(found) == ALL_CHECKS, text
    assert all(status == "ok" for status, _ in found.values()), text
    assert "17 ok, 0 warning(s), 0 problem(s)" in text


def test_healthy_simulator_every_line_ok():
    """Every line ok; then, on the same simulator, a topic of the wrong type is named."""
    result, wrong = run_against_sim("", [ARGS, f"{ARGS} --image-topic /tesse/odom"])
    assert_all_ok(*result)
    code, text, found = wrong
    assert code == 1, text
    assert found["image topic"][0] == "problem", text
    assert "/tesse/odom is nav_msgs/Odometry (from /tesse_sim), not sensor_msgs/Image" \
        in found["image topic"][1], text


def test_healthy_bgr8_on_wall_time_every_line_ok():
    """A correctly labelled bgr8 image is no fault, nor is wall time (no /clock); with the
    course's full mapping CSV as the palette (when ../shared has it) too."""
    doctor_args = [ARGS] + ([f"{ARGS} --csv {COURSE_CSV}"] if os.path.isfile(COURSE_CSV) else [])
    results = run_against_sim("encoding:=bgr8 use_sim_time:=false", doctor_args)
    for result in results:
        assert_all_ok(*result)
        assert "bgr8 matches the palette" in result[2]["channel order"][1]
        assert "no /clock, /use_sim_time false" in result[2]["clock"][1]


@pytest.mark.parametrize("fault", sorted(FAULTS))
def test_fault_is_named(fault):
    launch_args, exit_code, expected = FAULTS[fault]
    ((code, text, found),) = run_against_sim(launch_args)
    assert code == exit_code, text
    for name, (status, needle) in expected.items():
        assert name in found, text
        assert found[name][0] == status, text
        assert (needle.search(found[name][1]) if hasattr(needle, "search")
                else needle in found[name][1]), text
    others = {n: s for n, (s, _) in found.items() if n not in expected and s != "ok"}
    assert not others, f"other checks changed too: {others}\n{text}"


def test_no_master_is_one_line_and_exit_2():
    code, text = doctor(ros_env(free_port()), timeout=30.0)
    assert code == 2, text
    assert text.strip().count("\n") == 0, text
    assert text.startswith("problem ROS master: none reachable at"), text
    assert "Traceback" not in text


def test_help():
    code, text = doctor(ros_env(free_port()), args="--help", timeout=30.0)
    assert code == 0 and "--timeout" in text and "--csv" in text, text
