"""Channel order is checked, not trusted: does a seg image hold RGB or BGR data?

Some bridges label RGB data ``bgr8`` (the public tesse-ros-bridge does). A segmentation
image consists of the label palette's exact colors, so the right channel order is the
one under which (nearly) every sampled pixel is a palette color; with the channels
swapped almost none are. ``ChannelOrderCheck.verdict`` compares both on a sparse sample
of the pixels (a few thousand, a fraction of a millisecond) and says which order fits,
or nothing when the image is not decisive (too few palette pixels either way).
"""
from __future__ import annotations

from typing import Iterable, Optional, Tuple

import numpy as np

#: an order wins when it explains this many times more sampled pixels than the other ...
MIN_RATIO = 3.0
#: ... and at least this fraction of the sample
MIN_FRACTION = 0.2


def _codes(rgb: np.ndarray) -> np.ndarray:
    rgb = rgb.astype(np.int32)
    return (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]


class ChannelOrderCheck:
    """Compare an image's pixels, as given and with R and B swapped, with a palette."""

    def __init__(self, palette: Iterable[Tuple[int, int, int]], samples: int = 4000):
        self.palette = np.unique(_codes(np.asarray(list(palette), dtype=np.int32)))
        self.samples = samples

    def fractions(self, image_rgb: np.ndarray) -> Tuple[float, float]:
        """(fraction of sampled pixels in the palette as given, the same with R/B swapped)."""
        h, w = image_rgb.shape[:2]
        step = max(1, int(np.sqrt(h * w / max(1, self.samples))))
        px = image_rgb[::step, ::step, :3]
        if px.size == 0:
            return 0.0, 0.0
        as_is = np.isin(_codes(px), self.palette).mean()
        swapped = np.isin(_codes(px[..., ::-1]), self.palette).mean()
        return float(as_is), float(swapped)

    def verdict(self, image_rgb: np.ndarray) -> Optional[bool]:
        """True: the channels are swapped; False: as given; None: the image does not say."""
        as_is, swapped = self.fractions(image_rgb)
        if swapped >= MIN_FRACTION and swapped > MIN_RATIO * as_is:
            return True
        if as_is >= MIN_FRACTION and as_is > MIN_RATIO * swapped:
            return False
        return None


class ChannelOrderWatch:
    """The detectors' policy: check the first images, and again whenever the target label
    has not been seen for ``recheck_after`` frames; report each change of order once."""

    def __init__(self, check: ChannelOrderCheck, first: int = 3, recheck_after: int = 20):
        self.check = check
        self.first = first
        self.recheck_after = recheck_after
        self.swap = False
        self._checked = 0
        self._misses = 0

    @classmethod
    def of_labels(cls, labels) -> ChannelOrderWatch:
        """The watch over a seg image: the palette is every label's color (a LabelMap)."""
        return cls(ChannelOrderCheck(labels.rgb(n) for n in labels.labels()))

    def update(self, image_rgb: np.ndarray, found_target: Optional[bool]) -> Optional[bool]:
        """Called per image (``found_target``: did the last detection find the label; None
        before any). Returns the new ``swap`` when it changed, else None."""
        if found_target is False:
            self._misses += 1
        elif found_target:
            self._misses = 0
        due = self._checked < self.first or self._misses >= self.recheck_after
        if not due:
            return None
        self._checked += 1
        self._misses = 0
        v = self.check.verdict(image_rgb[..., ::-1] if self.swap else image_rgb)
        if v:                                    # the current order is the wrong one
            self.swap = not self.swap
            return self.swap
        return None

    def apply(self, image_rgb: np.ndarray, found_target: Optional[bool], encoding: str,
              topic: str) -> Tuple[np.ndarray, Optional[str]]:
        """``update``, then the image in RGB order and, when the order changed, the warning
        to log (naming the topic and the declared encoding)."""
        changed = self.update(image_rgb, found_target)
        note = None
        if changed is not None:
            note = (f"images on {topic} are labelled {encoding} but their colors match the "
                    f"label palette {'only with R and B swapped' if changed else 'as labelled'}"
                    f": using the {'swapped' if changed else 'declared'} channel order "
                    f"(color_order: as_labelled turns this check off)")
        return (np.ascontiguousarray(image_rgb[..., ::-1]) if self.swap else image_rgb), note
