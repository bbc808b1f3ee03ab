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
