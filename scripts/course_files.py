#!/usr/bin/env python3
"""Put the course's own files where the course's skeleton has them (all git-ignored: they are
the course's, never committed here).

    scripts/course_files.py --from DIR              # the label mapping CSV
    scripts/course_files.py --from DIR --datasets   # and the Module 1 image folders

DIR is a copy of the course's files: the mapping
``tesse_windridge_city_scene_segmentation_mapping.csv`` directly in DIR or in
``DIR/reference/``; with ``--datasets`` the folders ``test_images_cone``,
``test_images_citgo`` and ``test_images_localization`` anywhere up to two levels below DIR
(e.g. ``DIR/datasets/cone_dev/test_images_cone``). The CSV goes to the package root, where
every node then takes it as its default label table (``labels.default_csv``); the image
folders go beside ``computer_vision/cv_test.py``. The CSV is checked first (178 rows of
``label,r,g,b,a``, integer channels, no header): a wrong file is refused, exit 2, and
nothing is copied. ``make build`` runs this with ``--from ../shared`` when
``../shared/reference/`` exists, or with ``COURSE_DIR=DIR``.
"""
import argparse
import glob
import os
import shutil
import sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if os.path.join(REPO, "src") not in sys.path:
    sys.path.insert(0, os.path.join(REPO, "src"))

from visual_servoing_tesse.labels import (  # noqa: E402
    COURSE_CSV_NAME, LabelError, check_course_csv)

DATASET_FOLDERS = ("test_images_cone", "test_images_citgo", "test_images_localization")


def find_course_csv(src: str):
    """The course's mapping in ``src`` or ``src/reference``, or None."""
    for d in (src, os.path.join(src, "reference")):
        path = os.path.join(d, COURSE_CSV_NAME)
        if os.path.isfile(path):
            return path
    return None


def find_datasets(src: str):
    """{folder name: path} of the course's Module 1 folders up to two levels below ``src``."""
    found = {}
    for name in DATASET_FOLDERS:
        for pattern in (name, os.path.join("*", name), os.path.join("*", "*", name)):
            hits = sorted(glob.glob(os.path.join(src, pattern)))
            if hits:
                found[name] = hits[0]
                break
    return found


def install(src: str, root: str = REPO, datasets: bool = False) -> list:
    """Copy the course's files from ``src`` into the package at ``root``; returns lines to
    print. LabelError when the mapping is missing or is not the course's."""
    csv_path = find_course_csv(src)
    if csv_path is None:
        raise LabelError(f"no {COURSE_CSV_NAME} in {src} or {os.path.join(src, 'reference')}")
    rows = check_course_csv(csv_path)
    dest = os.path.join(root, COURSE_CSV_NAME)
    shutil.copyfile(csv_path, dest)
    out = [f"course files: {dest} ({len(rows)} rows, from {csv_path}): every node's default "
           "label table"]
    if datasets:
        for name, path in find_datasets(src).items():
            target = os.path.join(root, "computer_vision", name)
            if os.path.isdir(target):
                shutil.rmtree(target)
            shutil.copytree(path, target)
            out.append(f"course files: {target} (from {path})")
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="Copy the course's files (label mapping CSV, "
                                 "Module 1 images) where the course's skeleton has them.")
    ap.add_argument("--from", dest="src", required=True, metavar="DIR",
                    help="a copy of the course's files (the mapping CSV in DIR or DIR/reference)")
    ap.add_argument("--datasets", action="store_true",
                    help="also copy the test_images_* folders beside computer_vision/cv_test.py")
    args = ap.parse_args(argv)
    try:
        lines = install(os.path.abspath(args.src), datasets=args.datasets)
    except (LabelError, OSError) as exc:
        print(f"course_files: {exc}", file=sys.stderr)
        return 2
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
