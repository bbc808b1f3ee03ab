#!/usr/bin/env bash
# Debian 11's ROS 1 (ros_comm 1.15.9) calls threading.Thread.isAlive(), which Python 3.9 removed:
# rospy's signal handler, roslaunch's and rosunit's process monitors then end every Ctrl-C and
# every shutdown in "AttributeError: 'Thread' object has no attribute 'isAlive'". Upstream
# ros_comm 1.15.10 calls is_alive(); this applies that one-word change to the installed files.
# Usage (root): scripts/fix_ros_isalive.sh [--check]   (--check: say whether it is needed, exit 1 if so)
set -euo pipefail
lib=/usr/lib/python3/dist-packages
calls() { local f; for f in "$@"; do [ -f "$lib/$f" ] && grep -q '\.isAlive()' "$lib/$f" && echo "$lib/$f"; done; }
# rospy's and roslaunch's run at every shutdown: they decide; rosunit's (rarely reached; Debian
# 12 still has it) is mended with them
mapfile -t files < <(calls rospy/core.py roslaunch/pmon.py)
if [ ${#files[@]} -eq 0 ]; then exit 0; fi
mapfile -t files < <(calls rospy/core.py roslaunch/pmon.py rosunit/pmon.py)
if [ "${1:-}" = "--check" ]; then
  echo "${files[*]} call Thread.isAlive(), gone in Python $(python3 -c 'import sys; print("%d.%d" % sys.version_info[:2])'):" \
       "every ROS shutdown prints an AttributeError; fix: sudo bash scripts/fix_ros_isalive.sh"
  exit 1
fi
sed -i 's/\.isAlive()/.is_alive()/g' "${files[@]}"
echo "[fix_ros_isalive] Thread.isAlive() -> is_alive() in ${files[*]}"
