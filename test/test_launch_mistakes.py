"""Launch mistakes stop roslaunch before any node starts, with one line and exit code 1:
a bad choice, an argument name the file does not declare (roslaunch itself ignores it) with
the list of names it takes, a value that is not a number (it would make the controller exit
FATAL and respawn every few seconds). launch/include/check_args.py does the checking."""
import os
import subprocess
import xml.etree.ElementTree as ElementTree

import pytest

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")
LAUNCH = os.path.join(REPO, "launch")
#: the launch files a user starts (launch/include/ holds the shared parts)
USER_FILES = sorted(f for f in os.listdir(LAUNCH) if f.endswith(".launch"))

pytestmark = pytest.mark.skipif(not os.path.isfile(SETUP),
                                reason=f"catkin workspace not built ({SETUP}): make build")


def roslaunch(*args, mode="--nodes"):
    cmd = f"source {SETUP} && exec roslaunch {mode} visual_servoing_tesse " + " ".join(args)
    return subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)


def refused(*args, mode="--nodes"):
    out = roslaunch(*args, mode=mode)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "Traceback" not in out.stdout + out.stderr, out.stderr
    assert "traceback" not in out.stdout + out.stderr, out.stderr
    assert out.stdout.strip() == "", out.stdout        # no node listed, none started
    return out.stderr.strip().splitlines()[-1]


def declared(launch_file):
    names = []

    def walk(element):
        for child in element:
            if child.tag == "arg":
                names.append(child.get("name"))
            elif child.tag != "include":
                walk(child)
    walk(ElementTree.parse(os.path.join(LAUNCH, launch_file)).getroot())
    return names


@pytest.mark.parametrize("args, line", [
    (("parking.launch", "camera:=zeds"),
     "launch argument camera:=zeds is not one of: seg, rgb, zed"),
    (("line_follower.launch", "sim:=tess"),
     "launch argument sim:=tess is not one of: builtin, tesse, none"),
    (("parking.launch", "max_speed:=abc"), "launch argument max_speed:=abc is not a number (m/s)"),
    (("parking.launch", "max_speed:=-1"), "launch argument max_speed:=-1 is not above 0 (m/s)"),
    (("line_follower.launch", "speed:=fast"), "launch argument speed:=fast is not a number (m/s)"),
    (("parking_controller.launch", "mode:=park"),
     "launch argument mode:=park is not one of: parking, line_follow"),
    (("parking_controller.launch", "max_speed:=nan"),
     "launch argument max_speed:=nan is not a finite number (m/s)"),
])
def test_a_bad_value_is_one_line(args, line):
    assert refused(*args) == line


def test_an_unknown_name_is_refused_with_the_names_the_file_takes():
    line = refused("parking.launch", "trak:=cone_left")
    head = "parking.launch takes no argument trak:=cone_left; it takes: "
    assert line.startswith(head), line
    assert line[len(head):].split(", ") == sorted(declared("parking.launch"))


@pytest.mark.parametrize("launch_file", USER_FILES)
def test_every_user_launch_file_refuses_an_unknown_name(launch_file):
    assert refused(launch_file, "no_such_arg:=1").startswith(
        f"{launch_file} takes no argument no_such_arg:=1; it takes: ")


@pytest.mark.parametrize("launch_file", USER_FILES)
def test_every_declared_name_is_accepted(launch_file):
    """Each file with its defaults passes its own check."""
    out = roslaunch(launch_file)
    assert out.returncode == 0, out.stderr


def test_a_real_launch_stops_before_any_process(tmp_path):
    """Not just --nodes: roslaunch itself exits 1 with the one line and starts no master."""
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:11989", ROS_LOG_DIR=str(tmp_path))
    cmd = f"source {SETUP} && exec roslaunch visual_servoing_tesse parking.launch camera:=zeds"
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120,
                         env=env)
    assert out.returncode == 1, out.stdout + out.stderr
    assert out.stderr.strip().splitlines() == [
        "launch argument camera:=zeds is not one of: seg, rgb, zed"]
    assert "started roslaunch server" not in out.stdout
    assert "Traceback" not in out.stdout + out.stderr
