#!/usr/bin/env python3
"""Fails a launch with a clear message when a launch argument has an unknown value.

Usage (from a launch file): bad_arg.py NAME VALUE ALLOWED...
"""
import sys


def main() -> int:
    if len(sys.argv) < 3:
        print("bad_arg.py: usage: bad_arg.py NAME VALUE ALLOWED...", file=sys.stderr)
        return 2
    name, value, allowed = sys.argv[1], sys.argv[2], sys.argv[3:]
    allowed = [a for a in allowed if not a.startswith("__")]  # drop roslaunch's __name:= etc.
    print(f"launch argument {name}:={value} is not one of: {', '.join(allowed)}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
