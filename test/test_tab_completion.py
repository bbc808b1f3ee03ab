"""`rosrun visual_servoing_tesse <TAB>` offers the user's nodes and tools, each once, and no
test node or launch helper; `roslaunch visual_servoing_tesse <TAB>` offers the user's launch
files, no include part and no rostest file.

Runs rosbash's own completion function (as an interactive shell with bash-completion does
after `source catkin_ws/devel/setup.bash`): the workspace must be a visible folder (rosbash
skips every path with a hidden part), the sources must not be executable (rosbash also lists
every executable file below the package's source folder), and test nodes and helpers live
under share/ (which roslaunch searches and the completion does not)."""
import os
import re
import subprocess

import pytest

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")
ROSBASH = [p for p in ("/opt/ros/noetic/share/rosbash/rosbash",
                       "/usr/share/bash-completion/completions/rosbash",
                       "/usr/share/rosbash/rosbash") if os.path.isfile(p)]
PKG = "visual_servoing_tesse"

pytestmark = [
    pytest.mark.skipif(not os.path.isfile(SETUP),
                       reason=f"catkin workspace not built ({SETUP}): make build"),
    pytest.mark.skipif(not ROSBASH, reason="rosbash's completion script is not installed")]

COMPLETE = r'''
source "$1"; shift
complete -p rosrun >/dev/null 2>&1 || source "$ROSBASH"
fn=$(complete -p "$1" | sed -n 's/.*-F \([^ ]*\).*/\1/p')
COMP_WORDS=("$@"); COMP_CWORD=$(( $# - 1 )); COMP_LINE="$*"; COMP_POINT=${#COMP_LINE}
"$fn" "$1" "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD-1]}"
printf '%s\n' "${COMPREPLY[@]}"
'''


def complete(*words):
    out = subprocess.run(["bash", "-c", COMPLETE, "complete", SETUP, *words],
                         capture_output=True, text=True, timeout=120,
                         env=dict(os.environ, ROSBASH=ROSBASH[0]))
    assert out.returncode == 0, out.stderr
    return [w for w in out.stdout.split("\n") if w]


def user_tools():
    """The scripts in CMakeLists.txt's block for lib/visual_servoing_tesse/."""
    with open(os.path.join(REPO, "CMakeLists.txt")) as handle:
        text = handle.read()
    block = re.search(r"catkin_install_python\(PROGRAMS(.*?)DESTINATION "
                      r"\$\{CATKIN_PACKAGE_BIN_DESTINATION\}", text, re.S).group(1)
    return sorted(os.path.basename(p) for p in block.split())


def test_rosrun_offers_each_user_tool_once_and_nothing_else():
    offered = complete("rosrun", PKG, "")
    assert sorted(offered) == user_tools()
    assert len(offered) == len(set(offered))
    assert not [n for n in offered if n.endswith("_node.py") and "test" in n]
    for hidden in ("launch_note.py", "rosrun_test_node.py", "fault_camera_outage_node.py",
                   "safety_harness.py", "fault_harness.py", "Parking.cfg"):
        assert hidden not in offered


def test_rosrun_completes_a_prefix():
    assert complete("rosrun", PKG, "park") == ["parking_controller.py"]


def test_roslaunch_offers_the_launch_files_only():
    """roslaunch's completion offers every .launch and .test file below the package folder:
    launch/include/ holds parts of the task files (.xml), and catkin_ws's package folder has
    no test/ (the rostest files are linked under devel/share/)."""
    offered = complete("roslaunch", PKG, "")
    user = sorted(f for f in os.listdir(os.path.join(REPO, "launch")) if f.endswith(".launch"))
    assert sorted(offered) == user
    include = os.path.join(REPO, "launch", "include")
    assert not [f for f in os.listdir(include) if f.endswith((".launch", ".test"))]


def test_rostest_still_finds_every_test_file_and_its_includes():
    """`rostest visual_servoing_tesse X.test` resolves X.test through devel/share/."""
    tests = sorted(f for f in os.listdir(os.path.join(REPO, "test")) if f.endswith(".test"))
    script = ('source "$1"; shift; for t in "$@"; do roslaunch --files visual_servoing_tesse '
              '"$t" >/dev/null || echo "unresolved $t"; done')
    out = subprocess.run(["bash", "-c", script, "files", SETUP, tests[0],
                          "control_line_follow_rgb_dark.test", tests[-1]],
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0 and "unresolved" not in out.stdout, out.stdout + out.stderr
    links = os.path.join(REPO, "catkin_ws", "devel", "share", PKG, "rostests")
    assert sorted(os.listdir(links)) == tests


def test_no_source_file_is_executable():
    """An executable source would be offered a second time (beside its devel relay)."""
    files = subprocess.run(["git", "ls-files", "-s"], cwd=REPO, capture_output=True,
                           text=True, check=True).stdout.splitlines()
    executable = [line.split("\t")[1] for line in files if line.startswith("100755")]
    assert [f for f in executable if not f.startswith(".ci/")] == []
