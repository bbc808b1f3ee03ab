#!/usr/bin/env python3
"""Print the pins of requirements.txt that apply to another Python version, markers dropped.

    python scripts/requirements_for.py 3.8 [requirements.txt] > req-3.8.txt

pip evaluates a requirement's environment marker (``; python_version < "3.11"``) against
the interpreter it runs on, even with ``--python-version``; this evaluates them for the
version asked, so pip's resolver can be run for it (``make compat``), and
``make test-oldest`` can install the oldest set on this machine's Python.
"""
import argparse
import sys

from packaging.markers import default_environment
from packaging.requirements import InvalidRequirement, Requirement


def pins_for(lines, python_version: str) -> list:
    """The requirements of ``lines`` whose markers hold on ``python_version`` (e.g. "3.8")."""
    env = default_environment()
    major_minor = ".".join(python_version.split(".")[:2])
    env.update(python_version=major_minor, python_full_version=f"{major_minor}.0")
    out = []
    for n, raw in enumerate(lines, 1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        try:
            req = Requirement(line)
        except InvalidRequirement as exc:
            raise SystemExit(f"requirements line {n}: {exc}") from None
        if req.marker is None or req.marker.evaluate(env):
            req.marker = None
            out.append(str(req))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("python_version", help="e.g. 3.8")
    ap.add_argument("requirements", nargs="?", default="requirements.txt")
    args = ap.parse_args(argv)
    with open(args.requirements) as f:
        pins = pins_for(f, args.python_version)
    names = [Requirement(p).name.lower() for p in pins]
    twice = sorted({n for n in names if names.count(n) > 1})
    if twice:
        print(f"requirements_for: {', '.join(twice)} pinned twice for Python "
              f"{args.python_version}", file=sys.stderr)
        return 1
    print("\n".join(pins))
    return 0


if __name__ == "__main__":
    sys.exit(main())
