"""Segmentation label mapping: TESSE's CSV (``label,r,g,b,a``, no header) -> colors.

Every node's default table (``default_csv``) is the course's full mapping,
``tesse_windridge_city_scene_segmentation_mapping.csv`` (178 rows) at the package root
where the course's skeleton has it, when it is there: it is the course's file, not the
project's, so it is git-ignored and put there by ``scripts/course_files.py --from DIR``
(``make build`` runs it when it finds ``../shared/reference/`` or is given
``COURSE_DIR=``). Without it the default is the project's own table of the labels its
simulator renders (``params/tesse_labels.csv``, TESSE's colors). Every node also takes a
``csv_path`` param naming any other file.
"""
from __future__ import annotations

import csv
import os
from typing import Dict, List, Optional, Tuple

from .config import PARAMS_DIR

RGB = Tuple[int, int, int]

#: The package root: the folder holding params/ (the sources, or the install space's share folder).
PACKAGE_ROOT = os.path.dirname(PARAMS_DIR)
#: The project's own mapping file (installed with the package under params/).
DEFAULT_CSV = os.path.join(PARAMS_DIR, "tesse_labels.csv")
#: The course's full mapping's name, and where the skeleton keeps it (git-ignored here).
COURSE_CSV_NAME = "tesse_windridge_city_scene_segmentation_mapping.csv"
COURSE_CSV = os.path.join(PACKAGE_ROOT, COURSE_CSV_NAME)
#: [-] rows of the course's mapping (REFERENCE.md)
COURSE_CSV_ROWS = 178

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


def default_csv() -> str:
    """Every node's default table: the course's full mapping at the package root when it is
    there, else the project's own."""
    return COURSE_CSV if os.path.isfile(COURSE_CSV) else DEFAULT_CSV


def load_labels(path: Optional[str] = None) -> LabelMap:
    """The mapping at ``path``, or ``default_csv()`` when ``path`` is empty."""
    return LabelMap.from_csv(path or default_csv())


def check_course_csv(path: str) -> List[List[str]]:
    """The rows of a copy of the course's mapping, checked as the course ships it: exactly
    COURSE_CSV_ROWS rows of ``label,r,g,b,a`` with integer channels 0..255 and no header
    row; LabelError naming the file and line otherwise."""
    LabelMap.from_csv(path)   # readable, five fields, integers in 0..255 (a header fails)
    with open(path, newline="", encoding="utf-8-sig") as handle:
        rows = [r for r in csv.reader(handle) if r and "".join(r).strip()]
    if len(rows) != COURSE_CSV_ROWS:
        raise LabelError(f"{path}: {len(rows)} rows, the course's mapping has "
                         f"{COURSE_CSV_ROWS}: a partial or other file")
    return rows
