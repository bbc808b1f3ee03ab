"""The headless rqt_plot: time series recording, CSV, PNG, and a rosbag round trip."""
import csv
import os
import subprocess
import sys

import pytest

from visual_servoing_tesse.evaluation.timeseries import SeriesRecorder, numeric_fields, plot_series

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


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
