"""Shared by the rostest nodes that run the parking stack on the built-in simulator and
judge it against ground truth (safety_test_node.py, and through fault_harness.py the
fault_*_node.py).

* ``Recorder``: everything the checks need, from the topics: the minimum clearance
  between the car's footprint and the cone's surface (``control.safety.cone_clearance``
  with the controller's own params) on /tesse_sim/ground_truth/cone (20 Hz) and, once
  the cone's world position is known, on every /tesse_sim/ground_truth/pose (50 Hz);
  drive commands (stamp, wall arrival, speed), odometry speeds, the simulator's
  camera_info stamps, the detector's heartbeats, /rosout warnings and errors.
* ``wait_parked`` / ``judge_park``: the final rest, judged like the evaluation judges a
  run (``evaluation.metrics.parking_outcome``: cone centre 0.46-0.61 m ahead of the
  front bumper, within a bearing, at rest).
* ``check_logs``: no ERROR/FATAL or Traceback on /rosout nor in the run's log files
  (``scan_logs``: rospy's own transport retries are counted apart, not failed).
* ``pid_of``: a node's pid through its XML-RPC API (respawns and crashes show as a new one).

Times are sim seconds (/clock) unless a name says wall.
"""
import glob
import math
import os
import re
import sys
import threading
import time
import xmlrpc.client

import rosgraph
import rosnode
import rospkg
import rospy
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Header

from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.control.safety import cone_clearance
from visual_servoing_tesse.evaluation.metrics import ParkingCriteria, parking_outcome

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until  # noqa: E402

INJECTOR = "fault_injector"   # frame_id of everything a test node injects
STACK = ("/tesse_sim", "/cone_detector", "/homography_node", "/parking_controller")


def pid_of(name):
    """The pid of a running node, or None."""
    try:
        uri = rosnode.get_api_uri(rosgraph.Master(rospy.get_name()), name, skip_cache=True)
        if not uri:
            return None
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid(rospy.get_name())
        return pid if code == 1 else None
    except Exception:   # a node that is just dying or starting: no answer yet
        return None


def wait_stack(names=STACK, wall_timeout=60.0):
    """Wait until every node in ``names`` answers; then a moment for their publishers.

    Subscribing while a node's publishers are still registering makes rospy race its
    own handshakes (logged with a traceback, retried), hence the wait before ``Recorder``.
    """
    ok = wait_until(lambda: all(pid_of(n) for n in names), wall_timeout, step=0.1)
    time.sleep(0.5)
    return ok


def _yaw(q):
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


class Recorder:
    """Records the run; see the module's docstring. ``params``: the controller's
    (default: params/parking.yaml, what parking.launch loads)."""

    def __init__(self, params=None):
        self.params = params or load_controller_params()
        self.lock = threading.Lock()
        self.drives = []            # (stamp, wall arrival, speed)
        self.nonfinite = 0
        self.started = None         # sim time of the first moving command
        self.speed = None           # last odometry speed [m/s]
        self.odom = []              # (t, speed)
        self.odom_wall = []         # wall arrival of each odometry message
        self.cone = None            # last ground-truth cone (x, y) in base_link_gt
        self.min_clearance = math.inf   # [m] footprint to the cone's surface, ground truth
        self.min_clearance_at = None    # (t, x, y) where it happened
        self.min_gap = math.inf     # [m] closest the cone centre came to the front bumper
        self.cone_world = None      # (x, y) of the cone in world, from a cone + pose pair
        self.poses = {}             # stamp (ns) -> (x, y, yaw), the last second
        self.infos = []             # stamps of the simulator's camera_info
        self.beats = []             # (stamp, arrival) of /cone_detector/heartbeat
        self.bad_logs = []          # (node, level, text)
        self.warns = []             # (t, node, text)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=50)
        rospy.Subscriber("/tesse/odom", Odometry, self.on_odom, queue_size=50)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, self.on_cone,
                         queue_size=20)
        rospy.Subscriber("/tesse_sim/ground_truth/pose", PoseStamped, self.on_pose,
                         queue_size=50)
        rospy.Subscriber("/tesse/seg_cam/camera_info", CameraInfo, self.on_info, queue_size=20)
        rospy.Subscriber("/cone_detector/heartbeat", Header, self.on_beat, queue_size=50)
        # rostest starts no rosout node (no /rosout_agg): hear the nodes directly.
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=500)

    # --- callbacks
    def on_drive(self, msg):
        t, d = msg.header.stamp.to_sec(), msg.drive
        with self.lock:
            if not (math.isfinite(d.speed) and math.isfinite(d.steering_angle)):
                self.nonfinite += 1
            self.drives.append((t, time.time(), d.speed))
            if self.started is None and abs(d.speed) > 1e-3:
                self.started = t

    def on_odom(self, msg):
        v = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        with self.lock:
            self.speed = v
            self.odom.append((msg.header.stamp.to_sec(), v))
            self.odom_wall.append(time.time())

    def _clearance(self, t, x, y):
        """Under the lock: fold one ground-truth cone position into the minima."""
        p = self.params
        c = cone_clearance(x, y, p.vehicle, p.safety)
        if c < self.min_clearance:
            self.min_clearance, self.min_clearance_at = c, (t, x, y)
        self.min_gap = min(self.min_gap, math.hypot(x, y) - p.vehicle.bumper_offset)

    def on_cone(self, msg):
        t, x, y = msg.header.stamp.to_sec(), msg.point.x, msg.point.y
        with self.lock:
            self.cone = (x, y)
            self._clearance(t, x, y)
            pose = self.poses.get(msg.header.stamp.to_nsec())
            if pose is not None and self.cone_world is None:
                px, py, yaw = pose
                c, s = math.cos(yaw), math.sin(yaw)
                self.cone_world = (px + c * x - s * y, py + s * x + c * y)

    def on_pose(self, msg):
        p, t = msg.pose.position, msg.header.stamp
        pose = (p.x, p.y, _yaw(msg.pose.orientation))
        with self.lock:
            self.poses[t.to_nsec()] = pose
            if len(self.poses) > 60:
                for k in sorted(self.poses)[:-50]:
                    del self.poses[k]
            if self.cone_world is not None:    # the cone is static: 50 Hz ground truth
                dx, dy = self.cone_world[0] - pose[0], self.cone_world[1] - pose[1]
                c, s = math.cos(pose[2]), math.sin(pose[2])
                self._clearance(t.to_sec(), c * dx + s * dy, -s * dx + c * dy)

    def on_info(self, msg):
        if msg.header.frame_id != INJECTOR:
            with self.lock:
                self.infos.append(msg.header.stamp.to_sec())

    def on_beat(self, msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            self.beats.append((msg.stamp.to_sec(), now))

    def on_log(self, msg):
        if msg.name == rospy.get_name():
            return
        with self.lock:
            if "Traceback" in msg.msg or msg.level >= Log.ERROR:
                self.bad_logs.append((msg.name, msg.level, msg.msg[:500]))
            if msg.level == Log.WARN:
                self.warns.append((msg.header.stamp.to_sec(), msg.name, msg.msg))

    # --- queries
    def last_drive(self):
        with self.lock:
            return self.drives[-1] if self.drives else None

    def drives_between(self, t0, t1):
        """(stamp, speed) of the commands stamped in [t0, t1]."""
        with self.lock:
            return [(t, v) for t, _, v in self.drives if t0 <= t <= t1]

    def held_zero(self, t0, t1):
        """``(drives, moving, zero)`` of the commands stamped in [t0, t1]: all (stamp, speed),
        the stamps of the moving ones, and the stamp of the zero command that held (after the
        last moving one; the law itself may command zero for a moment), or None."""
        drives = self.drives_between(t0, t1)
        moving = [t for t, v in drives if v != 0.0]
        zero = next((t for t, v in drives if v == 0.0 and (not moving or t > moving[-1])), None)
        return drives, moving, zero

    def odom_between(self, t0, t1):
        with self.lock:
            return [(t, v) for t, v in self.odom if t0 <= t <= t1]

    def warnings(self, node=None, contains=""):
        with self.lock:
            return [(t, n, text) for t, n, text in self.warns
                    if (node is None or n == node) and contains in text]

    def figures(self):
        """The ground-truth figures every report carries."""
        with self.lock:
            at = self.min_clearance_at
            ahead = sum(1 for s, a in self.beats if a < s)   # stamp ahead of our /clock
            return {"min_clearance_m": round(self.min_clearance, 3),
                    "heartbeats": len(self.beats), "heartbeats_ahead_of_clock": ahead,
                    "min_clearance_at_xy": None if at is None else (round(at[1], 2),
                                                                    round(at[2], 2)),
                    "min_bumper_gap_m": round(self.min_gap, 3)}


def wait_parked(rec, t_from, wall_timeout, settle=1.5, need_camera=True, need_move=True,
                sim_deadline=None):
    """Sim time the car came to rest after ``t_from`` (odometry speed < 0.05 m/s and a
    zero command for ``settle`` s, with the camera on), or None within ``wall_timeout``
    (or once sim time passes ``sim_deadline``).

    Every fault here leaves the car short of the cone (stopped or still driving), so the
    rest that counts follows a moving command stamped after ``t_from`` (``need_move``): a
    car still held by the watchdog while the perception catches up is not parked.
    """
    still = None
    end = time.time() + wall_timeout
    while not rospy.is_shutdown() and time.time() < end:
        time.sleep(0.05)
        now = rospy.get_time()
        if sim_deadline is not None and now > sim_deadline:
            return None
        with rec.lock:
            speed = rec.speed
            cmd = rec.drives[-1][2] if rec.drives else None
            fresh = bool(rec.infos) and now - rec.infos[-1] < 0.5
            moved = any(t > t_from and abs(v) > 1e-3 for t, _, v in rec.drives[-400:])
        if now < t_from + 0.5 or speed is None or (need_move and not moved) or (
                need_camera and not fresh):
            still = None
            continue
        if speed < 0.05 and cmd is not None and abs(cmd) < 1e-6:
            still = still or now
            if now - still >= settle:
                return still
        else:
            still = None
    return None


def judge_park(tc, rec, parked_at, min_clearance=None, max_bearing_deg=5.0):
    """Assert the run ended parked (``evaluation.metrics.parking_outcome``, the bumper of
    params/robot.yaml) and never came too near; returns the figures."""
    p = rec.params
    floor = p.safety.min_clearance if min_clearance is None else min_clearance
    crit = ParkingCriteria.for_controller(p, max_bearing_deg=max_bearing_deg)
    with rec.lock:
        cone, nonfinite, started, speed = rec.cone, rec.nonfinite, rec.started, rec.speed
    out = rec.figures()
    tc.assertEqual(nonfinite, 0, "non-finite drive command")
    tc.assertIsNotNone(started, "the car never moved")
    tc.assertIsNotNone(cone, "no ground-truth cone")
    tc.assertGreaterEqual(out["min_clearance_m"], floor,
                          f"the footprint came within {out['min_clearance_m']:.3f} m of the "
                          f"cone's surface (at cone x, y = {out['min_clearance_at_xy']})")
    tc.assertIsNotNone(parked_at, f"the car did not come to rest ({out})")
    gap = math.hypot(*cone) - crit.bumper_offset
    bearing = math.degrees(math.atan2(cone[1], cone[0]))
    out.update(final_gap_m=round(gap, 3), final_bearing_deg=round(bearing, 2),
               parked_sim_s_after_start=round(parked_at - started, 2))
    ok, why = parking_outcome(cone, speed, crit)
    tc.assertTrue(ok, f"not parked: {why} (final gap to bumper {gap:.3f} m, bearing "
                      f"{bearing:.2f} deg, speed {speed:.2f} m/s)")
    return out


def scan_logs(paths):
    """Log records with 'Traceback' in the node log files: (ours, rospy's own), each a list
    of (path, record).

    rospy's own: logged by rospy.internal with every frame inside rospy or rosgraph -- its
    TCPROS layer reporting a handshake race or a socket closed under a dying node, which
    it handles (retries, or drops the connection). Anything with a frame of this package
    (or logged by a node, e.g. rospy's "bad callback") is ours.
    """
    ours, noise = [], []
    for path in paths:
        with open(path, errors="replace") as handle:
            text = handle.read()
        # A record starts with "[logger][LEVEL] date: message"; tracebacks continue it.
        for record in re.split(r"\n(?=\[[^\]\n]+\]\[[A-Z]+\] )", text):
            if "Traceback" not in record:
                continue
            frames = re.findall(r'File "([^"]+)"', record)
            # rospy's own loggers (rospy.internal, rospy.topics: Debian 11's 1.15.9 logs a
            # socket closed twice) with every frame inside rospy: transport noise, not ours
            internal = record.startswith("[rospy.") and frames and all(
                "/rospy/" in f or "/rosgraph/" in f for f in frames)
            (noise if internal else ours).append((path, record))
    return ours, noise


def run_log_files():
    """The node log files of this rostest run, but this test node's own."""
    log_dir = os.path.join(rospkg.get_log_dir(), rospy.get_param("/run_id", ""))
    return [p for p in glob.glob(os.path.join(log_dir, "*.log"))
            if not os.path.basename(p).startswith(rospy.get_name().strip("/"))]


def check_logs(tc, rec, report, allow_error=()):
    """No ERROR/FATAL or Traceback on /rosout (but from nodes in ``allow_error``), none
    in the run's log files; adds the counts to ``report``."""
    with rec.lock:
        bad = [b for b in rec.bad_logs if b[0] not in allow_error]
    paths = run_log_files()
    tracebacks, noise = scan_logs(paths)
    report["log_files_scanned"] = len(paths)
    report["rospy_transport_tracebacks"] = len(noise)
    for path, record in noise:   # the first line only: it names what rospy retried
        # (without its "Traceback (most recent call last):" tail, which the rostest runner
        # would take for a crash of this node)
        first = record.splitlines()[0].split(": Traceback")[0]
        rospy.logwarn("safety_test: rospy transport noise in %s: %s",
                      os.path.basename(path), first[:160])
    tc.assertFalse(bad, f"ERROR/FATAL or Traceback on /rosout: {bad[:3]}")
    tc.assertFalse(tracebacks, f"Traceback in the logs: {tracebacks[:2]}")


def log_report(name, report):
    """The one line per test the report is read from."""
    rospy.loginfo("safety_report: %s %s", name, report)
