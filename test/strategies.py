"""Hypothesis strategies shared by the property tests."""
import numpy as np
from hypothesis import strategies as st

from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera


@st.composite
def cameras(draw, w=None, h=None):
    """A random pinhole K (random size unless w, h given) and a random level mount."""
    w = draw(st.integers(16, 2000)) if w is None else w
    h = draw(st.integers(16, 2000)) if h is None else h
    fx = draw(st.floats(0.2, 3.0)) * max(w, h)
    fy = fx * draw(st.floats(0.8, 1.25))
    cx = draw(st.floats(0.0, w - 1.0))
    cy = draw(st.floats(0.0, h - 1.0))
    mount = CameraMount(draw(st.floats(-2.0, 4.0)), draw(st.floats(-1.0, 1.0)),
                        draw(st.floats(0.3, 3.0)))
    k = np.array([[fx, 0.0, cx], [0.0, fy, cy], [0.0, 0.0, 1.0]])
    return PinholeCamera(k, w, h, mount)
