"""Cone detection by SIFT + RANSAC homography and by multi-scale template matching.

Both take a BGR image and the BGR cone template and return ``((xmin, ymin), (xmax, ymax))``,
``((0, 0), (0, 0))`` when nothing is found. They work on OpenCV >= 4.4 (``cv2.SIFT_create``
is in the main module since the SIFT patent expired).

A plain orange cone has almost no texture, so SIFT finds few keypoints on it; template
matching (on saturation) fares better but is fooled by scale and clutter. cv_test.py
reports their scores.
"""

from typing import Optional, Tuple

import cv2
import numpy as np

Box = Tuple[Tuple[int, int], Tuple[int, int]]
NO_BOX: Box = ((0, 0), (0, 0))

MIN_MATCH_COUNT = 10  # RANSAC needs well over 4 matches to be trusted
RATIO = 0.75  # Lowe's ratio test
RANSAC_REPROJ = 5.0  # [px] inlier threshold of the homography
SCALES = np.linspace(0.15, 1.6, 30)  # template scales tried by template matching
MATCH_MIN_SCORE = 0.2  # normalised correlation below this is no match


def _sift() -> "cv2.SIFT":
    """OpenCV's SIFT detector (>= 4.4: main module; older contrib builds: xfeatures2d)."""
    if hasattr(cv2, "SIFT_create"):
        return cv2.SIFT_create()
    return cv2.xfeatures2d.SIFT_create()  # pragma: no cover - OpenCV < 4.4


def cd_sift_ransac(img: np.ndarray, template: np.ndarray) -> Box:
    """SIFT keypoints, ratio-test matches, RANSAC homography; the template's corners mapped."""
    sift = _sift()
    kp_t, des_t = sift.detectAndCompute(cv2.cvtColor(template, cv2.COLOR_BGR2GRAY), None)
    kp_i, des_i = sift.detectAndCompute(cv2.cvtColor(img, cv2.COLOR_BGR2GRAY), None)
    if des_t is None or des_i is None or len(kp_t) < 2 or len(kp_i) < 2:
        return NO_BOX
    matches = cv2.BFMatcher(cv2.NORM_L2).knnMatch(des_t, des_i, k=2)
    good = [p[0] for p in matches if len(p) == 2 and p[0].distance < RATIO * p[1].distance]
    if len(good) < MIN_MATCH_COUNT:
        return NO_BOX
    src = np.float32([kp_t[m.queryIdx].pt for m in good]).reshape(-1, 1, 2)
    dst = np.float32([kp_i[m.trainIdx].pt for m in good]).reshape(-1, 1, 2)
    hom, inliers = cv2.findHomography(src, dst, cv2.RANSAC, RANSAC_REPROJ)
    if hom is None or int(inliers.sum()) < MIN_MATCH_COUNT:
        return NO_BOX
    h, w = template.shape[:2]
    corners = np.float32([[0, 0], [0, h - 1], [w - 1, h - 1], [w - 1, 0]]).reshape(-1, 1, 2)
    mapped = cv2.perspectiveTransform(corners, hom).reshape(-1, 2)
    ih, iw = img.shape[:2]
    x0, y0 = np.clip(mapped.min(axis=0), 0, [iw, ih]).astype(int)
    x1, y1 = np.clip(mapped.max(axis=0), 0, [iw, ih]).astype(int)
    if x1 <= x0 or y1 <= y0:
        return NO_BOX
    return ((int(x0), int(y0)), (int(x1), int(y1)))


def _saturation(img: np.ndarray) -> np.ndarray:
    """HSV saturation channel: high on the dyed cone, low on grey floors, walls and white."""
    return cv2.cvtColor(img, cv2.COLOR_BGR2HSV)[:, :, 1]


def cd_template_matching(img: np.ndarray, template: np.ndarray,
                         scales: Optional[np.ndarray] = None) -> Box:
    """Best normalised cross-correlation of the template over scales, on saturation.

    Grey-level or edge matching finds almost nothing on a textureless cone (measured on
    the course photos: mean IoU 0.00 and 0.01); the saturation channel turns the cone on
    the template's white background into a bright silhouette on dark, which does match.
    The best location over all scales wins.
    """
    scales = SCALES if scales is None else scales
    image = _saturation(img)
    tmpl = _saturation(template)
    ih, iw = image.shape
    best, best_score = NO_BOX, MATCH_MIN_SCORE
    for s in scales:
        tw, th = int(tmpl.shape[1] * s), int(tmpl.shape[0] * s)
        if tw < 8 or th < 8 or tw > iw or th > ih:
            continue
        t = cv2.resize(tmpl, (tw, th), interpolation=cv2.INTER_AREA)
        res = cv2.matchTemplate(image, t, cv2.TM_CCOEFF_NORMED)
        _, score, _, (x, y) = cv2.minMaxLoc(res)
        if score > best_score:
            best, best_score = ((x, y), (x + tw, y + th)), score
    return best
