#!/usr/bin/env bash
# Builds the catkin workspace catkin_ws/ with this repo's package linked into its src/.
# The folder is visible (rosbash's TAB completion skips every path with a hidden part) and
# ignored by git.
# ackermann_msgs comes from the system where it exists, else from deps/ackermann_msgs.
set -euo pipefail
root=${1:-$(cd "$(dirname "$0")/.." && pwd)}
cd "$root"
ws=catkin_ws
mkdir -p $ws/src
# The package in src/ is a folder of links to the repo's top-level entries, not one link to
# the repo: that would put catkin_ws inside its own package tree, and rosrun's `find -L`
# then loops through it and offers every copy of a script. Dot entries (.venv, .git),
# catkin_ws/ itself, results/ and test/ stay out (rostest finds the .test files through
# links in devel/share/, CMakeLists.txt: roslaunch's TAB completion lists every .test file
# below the package folder).
pkg=$ws/src/visual_servoing_tesse
[ -L $pkg ] && rm $pkg
mkdir -p $pkg
find $pkg -mindepth 1 -maxdepth 1 -type l -delete
for entry in "$root"/*; do
  case ${entry##*/} in results|catkin_ws|test) continue ;; esac
  ln -sfn "$entry" "$pkg/${entry##*/}"
done
[ -f /opt/ros/noetic/setup.bash ] && { set +u; source /opt/ros/noetic/setup.bash; set -u; }

# Is there a system ackermann_msgs (outside this workspace)?
if env -u ROS_PACKAGE_PATH -u CMAKE_PREFIX_PATH bash -c \
    '[ -f /opt/ros/noetic/setup.bash ] && source /opt/ros/noetic/setup.bash; rospack find ackermann_msgs' \
    >/dev/null 2>&1; then
  rm -f $ws/src/ackermann_msgs
else
  ln -sfn "$root/deps/ackermann_msgs" $ws/src/ackermann_msgs
fi

py="$root/.venv/bin/python"
log=$ws/build.log
echo "[build] catkin_make in $ws (log: $log)"
if ! catkin_make -C $ws -DPYTHON_EXECUTABLE="$py" -DCATKIN_ENABLE_TESTING=ON \
    -DCMAKE_BUILD_TYPE=Release > $log 2>&1; then
  tail -n 40 $log
  echo "[build] catkin_make failed; full log in $log"
  exit 1
fi
# Relays an earlier build left in lib/visual_servoing_tesse/ for a script that is no longer a
# user tool there (test nodes and launch helpers live under share/, out of rosrun's TAB
# completion): catkin writes relays but never removes one.
relays=$ws/devel/lib/visual_servoing_tesse
if [ -d $relays ]; then
  tools=$(sed -n '/^catkin_install_python(PROGRAMS/,/DESTINATION/p' CMakeLists.txt |
    sed -n '1,/CATKIN_PACKAGE_BIN_DESTINATION/p' | grep -o '[A-Za-z0-9_]*\.py' || true)
  for relay in $relays/*.py; do
    [ -x "$relay" ] || continue     # relays only (unsourced_hint.py is a module)
    grep -qx "${relay##*/}" <<<"$tools" || rm -f "$relay"
  done
fi
echo "[build] done: source $ws/devel/setup.bash"
if [ -d .catkin_ws ]; then
  echo "[build] note: .catkin_ws/ is an old workspace from before the move to $ws/; nothing uses"
  echo "[build]   it any more (a shell that sourced it runs stale code): rm -rf .catkin_ws"
fi
