"""The package runs from a catkin install space (issue #25): `catkin_make install`, then in a
shell that sourced only install/setup.bash, `roslaunch visual_servoing_tesse parking.launch`
parks. Params, the label CSV and the launch helpers are found through ROS's package index
(the install space's share/), not the source tree. The install space holds the user's tools
only (no test node). Builds into its own folders (the workspace's build and devel stay as
they are): about a minute, plus the run."""
import os
import subprocess
import threading
import time

import pytest

from ros_helpers import free_port

from paths import REPO
WS = os.path.join(REPO, "catkin_ws")
PY = os.path.join(REPO, ".venv", "bin", "python")

pytestmark = pytest.mark.skipif(
    not (os.path.isfile(os.path.join(WS, "devel", "setup.bash")) and os.path.isfile(PY)),
    reason="catkin workspace not built: make build")


@pytest.fixture(scope="module")
def install(tmp_path_factory):
    root = tmp_path_factory.mktemp("install_space")
    cmd = (f"catkin_make -C {WS} --build {root}/build -DCMAKE_INSTALL_PREFIX={root}/install "
           f"-DCATKIN_DEVEL_PREFIX={root}/devel -DPYTHON_EXECUTABLE={PY} "
           f"-DCATKIN_ENABLE_TESTING=OFF install")
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=1200,
                         env={k: v for k, v in os.environ.items()
                              if not k.startswith(("ROS_", "CMAKE_PREFIX", "PYTHONPATH"))})
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return os.path.join(str(root), "install")


def clean_shell(install, command, port):
    """bash with nothing sourced but the install space (no devel, no source tree on paths)."""
    env = {"HOME": os.environ.get("HOME", "/tmp"), "PATH": "/usr/bin:/bin", "TERM": "dumb",
           "PYTHONUNBUFFERED": "1",   # the nodes' log lines as they come, not at exit
           "ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_HOSTNAME": "127.0.0.1"}
    return subprocess.Popen(["bash", "-c", f"source {install}/setup.bash && exec {command}"],
                            env=env, cwd="/tmp", stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def test_install_space_holds_the_user_tools_only(install):
    lib = os.path.join(install, "lib", "visual_servoing_tesse")
    names = sorted(os.listdir(lib))
    assert "parking_controller.py" in names and "check_tesse.py" in names
    assert not [n for n in names if "test" in n or n.startswith("fault_")], names
    share = os.path.join(install, "share", "visual_servoing_tesse")
    for sub in ("params", "launch", "libexec", "cfg"):
        assert os.path.isdir(os.path.join(share, sub)), sub
    assert os.path.isfile(os.path.join(share, "launch", "include", "check_args.py"))


def test_parking_launch_parks_from_the_install_space(install):
    port = free_port()
    proc = clean_shell(install, f"roslaunch -p {port} visual_servoing_tesse parking.launch",
                       port)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    deadline = time.time() + 300      # wall: the run itself takes about 8 s of sim time
    parked = False
    try:
        while not parked and time.time() < deadline and proc.poll() is None:
            time.sleep(0.5)
            parked = any("phase parked" in line for line in list(lines))
    finally:
        proc.send_signal(2)
        try:
            proc.wait(timeout=60)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
        reader.join(timeout=10)
    text = "".join(lines)
    assert parked, text[-4000:]
    assert "Traceback" not in text, text[-4000:]
    assert "[FATAL]" not in text and "[ERROR]" not in text, text[-4000:]


def test_a_launch_mistake_is_one_line_from_the_install_space(install):
    proc = clean_shell(install, "roslaunch --nodes visual_servoing_tesse parking.launch "
                                "camera:=zeds", free_port())
    out, _ = proc.communicate(timeout=120)
    assert proc.returncode == 1, out
    assert out.strip().splitlines()[-1] == (
        "launch argument camera:=zeds is not one of: seg, rgb, zed")
