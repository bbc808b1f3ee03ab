"""Segmentation label mapping: TESSE's CSV (``label,r,g,b,a``, no header) -> colors.

The project ships its own mapping of the labels its simulator renders
(``params/tesse_labels.csv``, TESSE's colors); every node takes a ``csv_path``
param, so users can point it at the course's full
``tesse_windridge_city_scene_segmentation_mapping.csv`` instead.
"""
from __future__ import annotations

import csv
import os
from typing import Dict, Optional, Tuple

from .config import PARAMS_DIR

RGB = Tuple[int, int, int]

#: The project's own mapping file (installed with the package under params/).
DEFAULT_CSV = os.path.join(PARAMS_DIR, "tesse_labels.csv")

#: TESSE renders pixels of no label (the sky) white.
UNLABELED_RGB: RGB = (255, 255, 255)


class LabelError(ValueError):
    """A mapping file is missing or malformed, or a label is not in it."""


class LabelMap:
    """Label name -> RGB color, as read from a mapping CSV."""

    def __init__(self, colors: Dict[str, RGB], source: str = "<memory>"):
        self._colors = dict(colors)
        self.source = source

    @classmethod
    def from_csv(cls, path: str) -> LabelMap:
        """Read a mapping CSV; raise LabelError naming the file and line on any problem."""
        if not path or not os.path.isfile(path):
            raise LabelError(f"segmentation mapping CSV not found: {path!r}")
        colors: Dict[str, RGB] = {}
        try:
            with open(path, newline="", encoding="utf-8-sig") as handle:
                for lineno, row in enumerate(csv.reader(handle), start=1):
                    cls._add_row(colors, path, lineno, row)
        except (OSError, UnicodeDecodeError, csv.Error) as exc:
            raise LabelError(f"segmentation mapping CSV {path!r} is unreadable: {exc}") from None
        if not colors:
            raise LabelError(f"segmentation mapping CSV has no rows: {path!r}")
        return cls(colors, source=path)

    @staticmethod
    def _add_row(colors: Dict[str, RGB], path: str, lineno: int, row) -> None:
        if not row or not "".join(row).strip():
            return
        if len(row) != 5:
            raise LabelError(
                f"{path}:{lineno}: expected 'label,r,g,b,a', got {len(row)} fields")
        name = row[0].strip()
        try:
            rgba = [int(v) for v in row[1:]]
        except ValueError:
            raise LabelError(
                f"{path}:{lineno}: color of {name!r} is not integers: {row[1:]}") from None
        if not name or any(v < 0 or v > 255 for v in rgba):
            raise LabelError(f"{path}:{lineno}: bad label or color out of 0..255: {row}")
        # TESSE's file repeats some labels with the same color; keep the first.
        colors.setdefault(name, (rgba[0], rgba[1], rgba[2]))

    def rgb(self, label: str) -> RGB:
        """Color of ``label``; LabelError naming the file when it is absent."""
        try:
            return self._colors[label]
        except KeyError:
            raise LabelError(f"label {label!r} is not in the mapping {self.source!r}") from None

    def bgr(self, label: str) -> RGB:
        r, g, b = self.rgb(label)
        return (b, g, r)

    def __contains__(self, label: str) -> bool:
        return label in self._colors

    def labels(self):
        return list(self._colors)


def load_labels(path: Optional[str] = None) -> LabelMap:
    """The mapping at ``path``, or the project's own when ``path`` is empty."""
    return LabelMap.from_csv(path or DEFAULT_CSV)
