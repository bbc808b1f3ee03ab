"""``gains_file:=`` (a tuning overlay, docs/tuning.md) reaches the controller from every launch
file that starts it, over params/parking.yaml and line_follower.yaml and under the speed
args, a relative path taken from roslaunch's directory (``roslaunch --dump-params``, offline,
no master). Skipped when the workspace is not built."""
import os
import subprocess

import pytest
import yaml

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")

pytestmark = pytest.mark.skipif(not os.path.isfile(SETUP),
                                reason=f"catkin workspace not built ({SETUP}): make build")


def dump(launch_file, *args, cwd=REPO):
    cmd = (f"source {SETUP} && exec roslaunch --dump-params visual_servoing_tesse {launch_file} "
           + " ".join(args))
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120,
                         cwd=cwd)
    assert out.returncode == 0, out.stderr
    return yaml.safe_load(out.stdout)


@pytest.mark.parametrize("launch_file, args", [
    ("parking.launch", ()), ("line_follower.launch", ()),
    ("parking_controller.launch", ()), ("parking_controller.launch", ("mode:=line_follow",))])
def test_the_overlay_sets_the_controllers_values(tmp_path, launch_file, args):
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "best.yaml").write_text(
        "k_speed: 1.234                    # [1/s]\ncurvature_slowdown: 2.5        # [m]\n")
    default = dump(launch_file, *args, cwd=str(tmp_path))
    tuned = dump(launch_file, *args, "gains_file:=results/best.yaml", cwd=str(tmp_path))
    assert default["/parking_controller/k_speed"] != 1.234
    assert tuned["/parking_controller/k_speed"] == 1.234
    assert tuned["/parking_controller/curvature_slowdown"] == 2.5
    changed = {k for k in tuned if tuned[k] != default.get(k)}
    assert changed == {"/parking_controller/k_speed", "/parking_controller/curvature_slowdown"}


def test_the_speed_args_still_win(tmp_path):
    gains = tmp_path / "best.yaml"
    gains.write_text("max_speed: 3.5\nline_speed: 3.5\n")
    p = dump("parking.launch", f"gains_file:={gains}", "max_speed:=1.5")
    assert p["/parking_controller/max_speed"] == 1.5
    p = dump("line_follower.launch", f"gains_file:={gains}", "speed:=2.5")
    assert p["/parking_controller/line_speed"] == 2.5
    assert dump("parking.launch", f"gains_file:={gains}")["/parking_controller/max_speed"] == 3.5
