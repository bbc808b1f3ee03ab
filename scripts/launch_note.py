#!/usr/bin/env python3
"""Prints its arguments as one line and exits 0: a launch file's note to the user (e.g.
`sim.launch rviz:=true` without a display), instead of a node that dies in red.

Usage (from a launch file): launch_note.py WORDS...
"""
import sys


def main() -> int:
    words = [a for a in sys.argv[1:] if not a.startswith("__")]   # roslaunch's __name:= etc.
    print(" ".join(words), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
