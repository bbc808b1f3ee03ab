"""Cone detection by color segmentation (Module 1): the course's API over the package's code.

``cd_color_segmentation(img, template)`` finds the orange traffic cone in a BGR photo and
returns its bounding box ``((xmin, ymin), (xmax, ymax))``, or ``((0, 0), (0, 0))`` when
there is none. The algorithm lives in ``visual_servoing_tesse.vision.cone_color`` (its
docstring describes it step by step): the same code runs in cone_detector's ``color`` mode
on camera frames, so a change scored here with ``python cv_test.py cone`` is the change
the car drives with.
"""

import os
import sys
from typing import Optional

import numpy as np

# The package's sources beside this folder (../src), so that `python cv_test.py cone` and a
# plain `python color_segmentation.py`-style import work from here without a sourced
# workspace or an installed package.
_SRC = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "src")
if _SRC not in sys.path:
    sys.path.insert(0, _SRC)

from visual_servoing_tesse.vision.cone_color import NO_BOX, Box, find_box  # noqa: E402

__all__ = ["NO_BOX", "Box", "cd_color_segmentation"]


def cd_color_segmentation(img: np.ndarray, template: Optional[np.ndarray] = None) -> Box:
    """Bounding box ((xmin, ymin), (xmax, ymax)) of the orange cone in a BGR image.

    ``template`` is unused (kept for the course's signature; any array or None). Returns
    ``((0, 0), (0, 0))`` when no cone-orange region is found or the image has no color (the
    course's ``map`` run passes a grayscale map). xmax/ymax are exclusive, as ``cv2.boundingRect``.
    """
    return find_box(img, rgb=False)
