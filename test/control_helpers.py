"""What the controller tests share: one tick of input and a step."""
from visual_servoing_tesse.geometry.pose import Pose2D

ORIGIN = Pose2D(0.0, 0.0, 0.0)


def drive(ctl, t, cone, pose=ORIGIN, frame=True):
    """Odometry at ``pose``, a camera frame (``frame``), the cone measured at ``cone``
    (x, y in base_link_gt, or None), then the controller's step, all at time ``t``."""
    ctl.on_odometry(t, pose)
    if frame:
        ctl.on_frame(t)
    if cone is not None:
        ctl.on_target(t, *cone)
    return ctl.step(t)


class RecordingLog:
    """The ``log`` of control.inputs / control.status_log, recording (level, text, every)."""

    def __init__(self):
        self.lines = []

    def info(self, text):
        self.lines.append(("INFO", text, None))

    def warn(self, text, every=None, key=None):
        self.lines.append(("WARN", text, every))

    def texts(self, level=None):
        return [t for lv, t, _ in self.lines if level is None or lv == level]
