#!/usr/bin/env bash
# Installs what `make build|test|demo` need, idempotently, and quickly when already there:
#   1. ROS 1: an existing /opt/ros/noetic, or Debian's ROS 1 packages (apt);
#   2. chromium + chromium-driver (apt) for the dashboard's browser test;
#   3. the project venv (.venv) with the pinned PyPI packages, seeing the system's ROS Python.
# Usage: scripts/bootstrap.sh <repo-root>
# VENV=dir REQUIREMENTS=file (both relative to the repo root) make another venv from another
# requirements file (`make test-oldest`: .venv-oldest with the oldest supported pins).
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"

say() { printf '[bootstrap] %s\n' "$*"; }

# Debian packages for ROS 1 (Debian 12 ships ROS Noetic-era packages without the noetic prefix).
DEB_PACKAGES=(
  ros-core-dev catkin python3-catkin-pkg catkin-lint
  python3-rospy python3-rostest python3-roslaunch python3-rosbag python3-rostopic
  python3-rosnode python3-rosservice python3-rosparam rosbash
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-nav-msgs
  python3-visualization-msgs python3-rosgraph-msgs python3-tf2-ros python3-tf2-msgs ros-tf2-msgs
  python3-dynamic-reconfigure libdynamic-reconfigure-config-init-mutex-dev
  python3-venv python3-dev
  rviz
)

if [ -f /opt/ros/noetic/setup.bash ]; then
  say "using ROS at /opt/ros/noetic"
else
  missing=()
  for p in "${DEB_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    if ! command -v apt-get >/dev/null; then
      say "ROS 1 is missing (${missing[*]}) and this is not a Debian-like system:"
      say "install ROS Noetic (or Debian's ROS 1 packages) and run again."
      exit 1
    fi
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    say "installing ${#missing[@]} Debian packages for ROS 1 (apt-get): ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
      "${missing[@]}" >/dev/null
  fi
fi

# Debian packages for the dashboard's headless-browser test (test/dashboard_browser.test):
# selenium drives them; and PostgreSQL for the tuning test of a study shared by workers
# (test/test_tune_postgres.py starts its own server on a private port and data dir).
TEST_DEB_PACKAGES=(chromium chromium-driver postgresql)
missing=()
for p in "${TEST_DEB_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}\n' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ] && command -v apt-get >/dev/null; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  say "installing Debian packages for the dashboard test (apt-get): ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends \
    "${missing[@]}" >/dev/null
fi

# The venv is made from the interpreter that has rospy (never the shell's pyenv python3).
ros_python=/usr/bin/python3
if ! "$ros_python" -c 'import rospy, catkin_pkg' 2>/dev/null; then
  say "error: $ros_python cannot import rospy and catkin_pkg; is ROS 1 installed?"
  exit 1
fi
# Debian 11's ros_comm calls Thread.isAlive() (gone since Python 3.9): say so, with the fix.
if ! isalive=$(bash "$root/scripts/fix_ros_isalive.sh" --check 2>&1); then
  say "warning: $isalive"
fi
venv=${VENV:-.venv}
requirements=${REQUIREMENTS:-requirements.txt}
stamp=$venv/.requirements.sha
want=$(sha256sum "$requirements" | cut -d' ' -f1)
if [ ! -x $venv/bin/python ] || [ "$(cat $stamp 2>/dev/null)" != "$want" ]; then
  if [ ! -x $venv/bin/python ]; then
    say "creating $venv (from $ros_python, seeing the system's ROS packages)"
    "$ros_python" -m venv --system-site-packages $venv
  fi
  say "installing PyPI packages from $requirements into $venv"
  # (pip's notes about absent local index folders of this machine's pip config are noise)
  if ! $venv/bin/python -m pip install -q --disable-pip-version-check -r "$requirements" 2>&1 \
      | { grep -v "^WARNING: Location '.*' is ignored" || true; }; then
    say "pip install -r $requirements failed (see above)"; exit 1
  fi
  echo "$want" > $stamp
fi
