"""The headless rqt_plot: time series recording, CSV, PNG, and a rosbag round trip."""
import csv
import os
import subprocess
import sys

import pytest

from ros_helpers import free_port, own_rosmaster, sourced

from visual_servoing_tesse.evaluation.timeseries import SeriesRecorder, numeric_fields, plot_series

from paths import REPO


class Inner:
    __slots__ = ("x", "y")

    def __init__(self):
        self.x, self.y = 1.5, 2


class Outer:
    __slots__ = ("header", "flag", "pos", "name")

    def __init__(self):
        self.header, self.flag, self.pos, self.name = object(), True, Inner(), "skip"


def test_numeric_fields_flatten_nested_and_skip_header_and_text():
    assert numeric_fields(Outer()) == {"flag": 1.0, "pos.x": 1.5, "pos.y": 2.0}


def test_recorder_csv_and_plot(tmp_path):
    rec = SeriesRecorder()
    for i in range(20):
        rec.add(100.0 + 0.05 * i, {"x_error": 2.0 - 0.1 * i, "y_error": 0.01 * i})
    rec.write_csv(str(tmp_path / "e.csv"))
    rows = list(csv.reader(open(tmp_path / "e.csv")))
    assert rows[0] == ["t", "x_error", "y_error"]
    assert len(rows) == 21 and float(rows[1][0]) == 0.0
    assert float(rows[-1][0]) == pytest.approx(0.95)
    png = plot_series(rec.relative_times(), {"x": rec.column("x_error")}, str(tmp_path / "e.png"))
    with open(png, "rb") as handle:
        assert handle.read(8) == b"\x89PNG\r\n\x1a\n"
    assert os.path.getsize(png) > 5000


def test_bag_to_plot(tmp_path):
    rosbag = pytest.importorskip("rosbag")
    msgs = pytest.importorskip("visual_servoing_tesse.msg")
    import rospy
    bag_path = str(tmp_path / "run.bag")
    with rosbag.Bag(bag_path, "w") as bag:
        for i in range(30):
            m = msgs.parking_error(x_error=3.0 - 0.1 * i, y_error=0.2, distance_error=3.0 - 0.1 * i)
            bag.write("/parking_error", m, rospy.Time(10 + 0.05 * i))
    out = str(tmp_path / "plots" / "err")
    res = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "plot_errors.py"),
                          "--bag", bag_path, "--out", out], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0, res.stderr
    rows = list(csv.reader(open(out + ".csv")))
    assert rows[0] == ["t", "x_error", "y_error", "distance_error"] and len(rows) == 31
    assert float(rows[-1][1]) == pytest.approx(0.1, abs=1e-5)
    assert os.path.getsize(out + ".png") > 5000


def test_missing_bag_is_a_clear_error(tmp_path):
    res = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "plot_errors.py"),
                          "--bag", str(tmp_path / "none.bag")], capture_output=True, text=True)
    assert res.returncode == 2 and "no such bag file" in res.stderr


# --- live recording, run unsourced as the README shows (.venv/bin/python scripts/...)
DEVEL_SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")
PLOT = os.path.join(REPO, "scripts", "plot_errors.py")
needs_ws = pytest.mark.skipif(not os.path.isfile(DEVEL_SETUP),
                              reason="catkin workspace not built: make build")


def _unsourced_env(uri):
    """A shell that never sourced ROS or the workspace: only the master's address."""
    return {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/tmp"),
            "ROS_MASTER_URI": uri, "ROS_HOSTNAME": "127.0.0.1"}


def _sourced(command):
    return sourced(DEVEL_SETUP, command)


@pytest.fixture
def master():
    with own_rosmaster(DEVEL_SETUP) as m:
        yield m


@needs_ws
def test_ctrl_c_before_any_master_is_one_line_not_a_traceback(tmp_path):
    import signal
    import time
    uri = f"http://127.0.0.1:{free_port()}/"      # nobody listens there
    # -X faulthandler: if it hangs, SIGABRT makes it print where (a CI run hung once)
    proc = subprocess.Popen([sys.executable, "-X", "faulthandler", PLOT, "--out",
                             str(tmp_path / "e")],
                            env=_unsourced_env(uri), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    import select
    ready, _, _ = select.select([proc.stderr], [], [], 30.0)
    if not ready:
        proc.kill()
        pytest.fail("plot_errors said nothing within 30 s with no master up")
    first = proc.stderr.readline()
    assert "no ROS master at" in first and "waiting" in first, first
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=30)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGABRT)
        out, err = proc.communicate(timeout=30)
        pytest.fail(f"plot_errors still waiting 30 s after Ctrl-C; where it was:\n{err[-4000:]}")
    assert proc.returncode == 1, out + err
    assert "Traceback" not in out + err and "ROSInitException" not in err, err
    assert "stopped before anything was recorded" in err
    assert not os.path.exists(tmp_path / "e.csv")


PUBLISHER = r'''
import time, rospy
from rosgraph_msgs.msg import Clock
from visual_servoing_tesse.msg import parking_error
rospy.init_node("fake_controller")
clock = rospy.Publisher("/clock", Clock, queue_size=10)
pub = rospy.Publisher("/parking_error", parking_error, queue_size=100)
deadline = time.time() + 60
while pub.get_num_connections() == 0 and time.time() < deadline:
    time.sleep(0.05)
time.sleep(0.5)
for i in range(5):          # before any /clock: ROS time is 0 in the recorder
    pub.publish(parking_error(9.0, 9.0, 9.0))
    time.sleep(0.05)
t = 120.0
while time.time() < deadline:
    clock.publish(Clock(clock=rospy.Time.from_sec(t)))
    pub.publish(parking_error(1.0, 0.5, 1.1))
    t += 0.05
    time.sleep(0.02)
'''


@needs_ws
def test_live_unsourced_with_sim_time_drops_samples_before_clock(master, tmp_path):
    proxy, uri, env = master
    proxy.setParam("/pytest", "/use_sim_time", True)
    out = str(tmp_path / "live")
    rec = subprocess.Popen([sys.executable, PLOT, "--duration", "3", "--out", out],
                           env=_unsourced_env(uri), stdout=subprocess.PIPE,
                           stderr=subprocess.PIPE, text=True)
    pub = subprocess.Popen(_sourced(f"python -c '{PUBLISHER}'"), env=env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        stdout, stderr = rec.communicate(timeout=120)
    finally:
        pub.kill()
        pub.communicate()
    assert rec.returncode == 0, stdout + stderr
    assert "Traceback" not in stdout + stderr and "Cannot load message class" not in stderr
    assert "before the first /clock" in stderr
    rows = list(csv.reader(open(out + ".csv")))
    assert rows[0] == ["t", "x_error", "y_error", "distance_error"]
    times = [float(r[0]) for r in rows[1:]]
    assert len(times) > 20
    assert 2.0 <= times[-1] <= 3.5, times[-1]          # 3 s of sim time, not 0-120 s
    assert all(float(r[1]) == pytest.approx(1.0) for r in rows[1:])   # none from before /clock


def test_two_topics_from_a_bag_also_share_one_plot(tmp_path):
    rosbag = pytest.importorskip("rosbag")
    import rospy
    from std_msgs.msg import Float32
    bag_path = str(tmp_path / "line.bag")
    with rosbag.Bag(bag_path, "w") as bag:
        for i in range(40):   # the estimate at 20 Hz, the truth at 10 Hz and starting later
            bag.write("/line_follow/cross_track_error", Float32(0.1), rospy.Time(50 + 0.05 * i))
            if i % 2 and i > 4:
                bag.write("/tesse_sim/ground_truth/cross_track_error", Float32(0.12),
                          rospy.Time(50 + 0.05 * i))
    out = str(tmp_path / "line")
    res = subprocess.run([sys.executable, os.path.join(REPO, "scripts", "plot_errors.py"),
                          "--bag", bag_path, "--out", out, "--topics",
                          "/line_follow/cross_track_error,/tesse_sim/ground_truth/"
                          "cross_track_error"], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    for name in ("line_line_follow_cross_track_error.csv",
                 "line_tesse_sim_ground_truth_cross_track_error.png", "line_all.png"):
        assert os.path.getsize(tmp_path / name) > 400, name
    assert "wrote " + out + "_all.png" in res.stdout


def _plot_module():
    """scripts/plot_errors.py as a module (it is a script, not in the package)."""
    from script_helpers import load_script
    return load_script("plot_errors")


def test_ctrl_c_inside_the_master_check_is_not_swallowed(monkeypatch):
    # rosgraph.is_master_online() has a bare except: a Ctrl-C landing inside its XMLRPC
    # call is swallowed there, and a caller that only polls it waits for ever. Here every check gets
    # the SIGINT in the middle and swallows what it raises, as that call would.
    import signal
    import time
    pytest.importorskip("rosgraph")
    mod = _plot_module()
    calls = []

    def online_swallowing():
        calls.append(1)
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)
        except BaseException:
            pass
        return len(calls) > 5            # a master "comes up" on the 6th check
    monkeypatch.setattr(mod, "master_answers", lambda _uri: online_swallowing())
    before = signal.getsignal(signal.SIGINT)
    with pytest.raises(mod.NoMaster):
        mod.wait_for_master()
    assert signal.getsignal(signal.SIGINT) is before     # its handler is gone again
    assert len(calls) <= 2


def test_a_port_that_never_answers_is_no_master():
    # something listens but never answers (not a master): each check ends in its timeout
    import socket
    import time
    mod = _plot_module()
    with socket.socket() as srv:
        srv.bind(("127.0.0.1", 0))
        srv.listen(1)
        t0 = time.monotonic()
        assert mod.master_answers(f"http://127.0.0.1:{srv.getsockname()[1]}/", 0.5) is False
        assert time.monotonic() - t0 < 5.0
    assert socket.getdefaulttimeout() is None          # left as it was


def test_every_series_stays_visible_where_they_coincide(tmp_path):
    """parking: x_error equals distance_error while the cone is straight ahead; the later
    series is drawn thinner and dashed over the earlier one, so neither hides the other."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    drawn = []
    real_plot = plt.Axes.plot

    def spy(ax, *args, **kwargs):
        drawn.append(kwargs)
        return real_plot(ax, *args, **kwargs)
    plt.Axes.plot = spy
    try:
        same = [3.0, 2.0, 1.0, 0.5]
        plot_series([0, 1, 2, 3], {"x_error": same, "y_error": [0.0] * 4,
                                   "distance_error": same}, str(tmp_path / "p.png"))
    finally:
        plt.Axes.plot = real_plot
    widths = [k["linewidth"] for k in drawn]
    styles = [k["linestyle"] for k in drawn]
    assert widths == sorted(widths, reverse=True) and widths[0] > widths[-1]
    assert styles[0] == "-" and styles[2] != "-"


@needs_ws
@pytest.mark.parametrize("launch_file", ["parking.launch", "line_follower.launch"])
def test_plot_true_starts_the_recorder_first(launch_file, tmp_path):
    """plot:=true: plot_errors.py is the launch's first node (it subscribes before the
    controller publishes) and writes where plot_out says; roslaunch's remaps are ignored."""
    out = subprocess.run(_sourced(f"roslaunch --nodes visual_servoing_tesse {launch_file} "
                                  f"plot:=true plot_out:={tmp_path}/run"),
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == "/plot_errors"
    args = subprocess.run(_sourced(f"roslaunch --args /plot_errors visual_servoing_tesse "
                                   f"{launch_file} plot:=true plot_out:={tmp_path}/run"),
                          capture_output=True, text=True, timeout=120)
    assert f"--out {tmp_path}/run __name:=plot_errors" in args.stdout, args.stdout
    res = subprocess.run([sys.executable, PLOT, "--bag", str(tmp_path / "none.bag"),
                          "__name:=plot_errors", "__log:=/tmp/x.log"],
                         capture_output=True, text=True)
    assert res.returncode == 2 and "no such bag file" in res.stderr, res.stderr
