"""CameraInfoGate: plausibility before trust for camera_info."""
import numpy as np

from visual_servoing_tesse.geometry.camera import CameraMount, intrinsics_from_fov
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate, implausible

K = intrinsics_from_fov(720, 480, np.radians(60.0))
MOUNT = CameraMount(1.5, 0.05, 1.03)


def wrong_k():
    """The adversarial one: fx, fy x3, cy +60 (finite, pinhole-shaped)."""
    k = K.copy()
    k[0, 0] *= 3
    k[1, 1] *= 3
    k[1, 2] += 60
    return k


def test_first_plausible_one_is_adopted_and_repeats_are_quiet():
    gate = CameraInfoGate(MOUNT, adopt_after=5.0)
    first = gate.offer(K, 720, 480, 0.0)
    assert first.adopted and first.problem is None and first.camera.width == 720
    again = gate.offer(K.copy(), 720, 480, 0.05)
    assert not again.adopted and again.problem is None and again.camera is first.camera


def test_a_jump_is_held_back_while_the_accepted_one_reappears():
    gate = CameraInfoGate(MOUNT, adopt_after=5.0)
    accepted = gate.offer(K, 720, 480, 0.0).camera
    t = 0.0
    for _ in range(200):                       # 10 s of interleaved right and wrong ones
        t += 0.05
        v = gate.offer(wrong_k(), 720, 480, t)
        assert v.camera is accepted and not v.adopted and "held back" in v.problem
        gate.offer(K, 720, 480, t + 0.01)


def test_a_persistent_change_is_adopted_after_adopt_after():
    gate = CameraInfoGate(MOUNT, adopt_after=5.0)
    gate.offer(K, 720, 480, 0.0)
    k2 = intrinsics_from_fov(720, 480, np.radians(45.0))     # a real lens change
    for i in range(1, 200):
        v = gate.offer(k2, 720, 480, 0.05 * i)
        held = 0.05 * (i - 1)                    # since the first offer, at t = 0.05
        if held < 5.0 - 1e-9:
            assert not v.adopted, i
        if v.adopted:
            break
    assert v.adopted and abs(v.camera.k[0, 0] - k2[0, 0]) < 1e-9
    assert 5.0 - 1e-9 <= held < 5.1


def test_images_of_the_new_size_confirm_a_resolution_change():
    gate = CameraInfoGate(MOUNT)
    gate.offer(K, 720, 480, 0.0)
    k2 = intrinsics_from_fov(640, 360, np.radians(60.0))
    assert not gate.offer(k2, 640, 360, 0.1).adopted
    assert not gate.corroborate(720, 480).adopted            # still the old images
    v = gate.corroborate(640, 360)
    assert v.adopted and (v.camera.width, v.camera.height) == (640, 360)


def test_unusable_and_implausible_ones():
    gate = CameraInfoGate(MOUNT)
    v = gate.offer(np.zeros(9), 720, 480, 0.0)
    assert v.camera is None and "unusable" in v.problem
    bad = K.copy()
    bad[0, 2] = 700.0                                        # principal point at the edge
    v = gate.offer(bad, 720, 480, 0.0)
    assert v.camera is None and "centre" in v.problem        # not trusted at first sight
    assert implausible(gate.offer(K, 720, 480, 0.1).camera) is None
    assert gate.camera is not None                           # a plausible one is taken


def flip_flop(seconds=12.0, rate=20.0):
    """Two cameras on one topic (720x480 and 360x240, each with its images): the images of
    each confirm its camera_info in turn, so the adopted camera flips on every frame.
    Yields (time, verdict) of every offer and image."""
    gate = CameraInfoGate(MOUNT, adopt_after=5.0)
    half = K / 2.0
    half[2, 2] = 1.0
    for i in range(int(seconds * rate)):
        t = i / rate
        for k, w, h in ((K, 720, 480), (half, 360, 240)):
            yield t, gate.offer(k, w, h, t)
            yield t + 0.001, gate.corroborate(w, h)


def test_a_flip_flopping_camera_info_is_one_warning_per_kind_per_period():
    from visual_servoing_tesse.geometry.camera_info import GateLog
    log = GateLog(period=5.0)
    adoptions, lines = 0, []
    for t, verdict in flip_flop():
        line = log.problem(verdict, t)
        if line:
            lines.append(("problem", verdict.kind, line))
        if verdict.adopted:
            adoptions += 1
            line = log.changed(f"camera {verdict.camera.width}x{verdict.camera.height}", t)
            if line:
                lines.append(("changed", None, line))
    # every image adopted the other camera: one warning each (the old logging), 480 in 12 s
    assert adoptions >= 450
    changed = [text for what, _, text in lines if what == "changed"]
    assert len(changed) == 3, changed              # t = 0, 5, 10 s of 12 s
    assert changed[0].startswith("camera_info changed and persisted: camera ")
    assert "more like it" not in changed[0]
    assert "(and 1" in changed[1] and "more like it since the last such line)" in changed[1]
    assert sum(what == "problem" for what, _, _ in lines) <= 3 * 3


def test_gate_log_throttles_each_kind_on_its_own():
    from visual_servoing_tesse.geometry.camera_info import GateLog
    gate, log = CameraInfoGate(MOUNT, adopt_after=5.0), GateLog(period=5.0)
    gate.offer(K, 720, 480, 0.0)
    bad_k = np.full((3, 3), np.nan)
    said = []
    for i in range(110):                        # 5.5 s, 20 Hz: jumped and unusable interleaved
        t = 0.05 * (i + 1)
        for k in (wrong_k(), bad_k):
            v = gate.offer(k, 720, 480, t)
            line = log.problem(v, t)
            if line:
                said.append((v.kind, line))
        gate.offer(K, 720, 480, t + 0.01)      # the true one is still there: no adoption
    assert [kind for kind, _ in said] == ["jumped", "unusable", "jumped", "unusable"], said
    assert "held back (it jumped" in said[0][1] and "unusable camera_info" in said[1][1]
    assert "(and 99 more like it" in said[2][1]
    assert log.problem(gate.offer(K, 720, 480, 6.0), 6.0) is None     # no problem, no line
