#!/usr/bin/env bash
# `make test-debian11`: pytest and every rostest on Debian 11 (bullseye: Python 3.9, Debian's
# ROS 1 packages with rospy 1.15.9), in a chroot made with debootstrap.
#
# The chroot is cached (DEBIAN11_ROOT, default /var/cache/visual_servoing_tesse/debian11) with
# the Debian packages and the venv it has installed, so a second run only copies the work tree,
# builds and tests. Inside it the package builds and runs exactly as on Debian 12: `make build`
# installs the ROS debs it lacks, the venv takes requirements.txt's pins for its Python (the
# 3.8-3.10 set), and ../shared is mounted read-only beside the copy when it exists.
# Needs root (chroot, mounts) and Debian's package registry. DEBIAN11_MIRROR picks the mirror.
# Usage: scripts/test_debian11.sh <repo-root> [make targets inside; default: pytest rostest]
# Each target runs (and is timed) even when one before it failed; the exit code is the
# first failure's. ROSTESTS="a.test b.test" runs only those rostests (run_rostests.sh).
set -euo pipefail
root=$(cd "${1:-$(dirname "$0")/..}" && pwd)
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(pytest rostest)
chroot_dir=${DEBIAN11_ROOT:-/var/cache/visual_servoing_tesse/debian11}
mirror=${DEBIAN11_MIRROR:-http://deb.debian.org/debian}
say() { printf '[debian11] %s\n' "$*"; }
took() { say "$1: $(( (SECONDS - $2) / 60 )) min $(( (SECONDS - $2) % 60 )) s"; }
start=$SECONDS

if [ "$(id -u)" -ne 0 ]; then
  say "needs root (debootstrap, chroot and mounts): run it as root, e.g. sudo make test-debian11"
  exit 1
fi
if ! command -v debootstrap >/dev/null; then
  say "installing debootstrap (apt-get)"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends debootstrap >/dev/null
fi

if [ ! -f "$chroot_dir/.vst-ready" ]; then
  if ! wget -q --spider -T 20 -t 2 "$mirror/dists/bullseye/InRelease"; then
    say "FAILED: cannot build the Debian 11 chroot: $mirror/dists/bullseye/InRelease is not reachable (no network to Debian's registry?)"
    exit 1
  fi
  say "creating the bullseye chroot in $chroot_dir (debootstrap from $mirror, ~2-5 min)"
  rm -rf "$chroot_dir.partial"
  mkdir -p "$(dirname "$chroot_dir")"
  if ! debootstrap --variant=minbase --include=ca-certificates bullseye "$chroot_dir.partial" \
      "$mirror" > "$chroot_dir.debootstrap.log" 2>&1; then
    tail -n 20 "$chroot_dir.debootstrap.log"
    say "FAILED: cannot build the Debian 11 chroot: debootstrap from $mirror failed (log: $chroot_dir.debootstrap.log)"
    exit 1
  fi
  cat > "$chroot_dir.partial/etc/apt/sources.list" <<EOF
deb $mirror bullseye main
deb $mirror bullseye-updates main
EOF
  rm -rf "$chroot_dir"
  mv "$chroot_dir.partial" "$chroot_dir"
  touch "$chroot_dir/.vst-ready"
  # (no bullseye-security: its index names packages that the registry here answers with 404;
  # a throwaway test chroot does not need them)
  took "chroot ready (debootstrap)" "$start"
else
  say "using the cached chroot $chroot_dir"
fi

mounts=()
cleanup() {
  local m
  for ((i=${#mounts[@]}-1; i>=0; i--)); do
    m=${mounts[$i]}
    umount -R "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true
  done
}
trap cleanup EXIT
mount_in() {   # mount_in <target below the chroot> <mount arguments...>
  local target=$chroot_dir$1; shift
  mkdir -p "$target"
  mount "$@" "$target"
  mounts+=("$target")
}
mount_in /proc -t proc proc
mount_in /sys -t sysfs sysfs
mount_in /dev --rbind /dev
mount --make-rslave "$chroot_dir/dev"
cp -L /etc/resolv.conf "$chroot_dir/etc/resolv.conf"
# roslaunch resolves localhost and this machine's name (its master URI): the same hosts file
cp -L /etc/hosts "$chroot_dir/etc/hosts"
# The chroot trusts what this machine trusts (a local CA of a proxy in front of PyPI, say).
mkdir -p "$chroot_dir/usr/local/share/ca-certificates"
for crt in /usr/local/share/ca-certificates/*.crt; do
  [ -f "$crt" ] && cp -L "$crt" "$chroot_dir/usr/local/share/ca-certificates/"
done

# The work tree (tracked and untracked files git does not ignore) into /build; the copy's
# .venv stays between runs (bootstrap.sh refreshes it when requirements.txt changes).
copy=$chroot_dir/build/visual_servoing_tesse
mkdir -p "$copy"
find "$copy" -mindepth 1 -maxdepth 1 ! -name .venv -exec rm -rf {} +
if git -C "$root" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  git -C "$root" ls-files -z -co --exclude-standard \
    | tar -C "$root" --null -T - -cf - | tar -C "$copy" -xf -
else
  tar -C "$root" --exclude=./.venv --exclude=./.venv-oldest --exclude=./results \
    --exclude='./*catkin_ws' -cf - . | tar -C "$copy" -xf -
fi
if [ -d "$root/../shared" ]; then
  mount_in /build/shared --bind "$(cd "$root/../shared" && pwd)"
  mount -o remount,bind,ro "$chroot_dir/build/shared"
  say "../shared mounted read-only beside the copy"
else
  say "no ../shared beside the repo: tests that need the course's data skip"
fi

# A clean environment, but for CI and the network settings of this machine (proxies, an index).
pass_env=()
for v in CI http_proxy https_proxy no_proxy HTTP_PROXY HTTPS_PROXY NO_PROXY PIP_INDEX_URL \
    PIP_DEFAULT_TIMEOUT ROSTESTS; do
  [ -n "${!v:-}" ] && pass_env+=("$v=${!v}")
done
in_chroot() {
  chroot "$chroot_dir" /usr/bin/env -i HOME=/root LANG=C.UTF-8 PYTHONUNBUFFERED=1 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "${pass_env[@]}" "$@"
}
say "tools for the build (apt-get: make, g++, cmake, git, procps, python3)"
t=$SECONDS
in_chroot bash -c 'command -v make >/dev/null && command -v g++ >/dev/null && command -v git >/dev/null \
  && command -v pgrep >/dev/null && command -v python3 >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -qq --no-install-recommends make g++ cmake git procps python3 >/dev/null; }'
in_chroot update-ca-certificates >/dev/null 2>&1 || true
took "tools" "$t"
say "$(in_chroot bash -c '. /etc/os-release; echo "$PRETTY_NAME, $(python3 --version)"')"
rc=0
t=$SECONDS
in_chroot bash -c "cd /build/visual_servoing_tesse && make build" || rc=$?
took "make build (Debian's ROS packages, the venv, the workspace)" "$t"
if [ $rc -eq 0 ]; then
  # bullseye's ros_comm 1.15.9 calls Thread.isAlive(), which Python 3.9 removed: every node's
  # Ctrl-C and every roslaunch shutdown ends in an AttributeError traceback. bootstrap.sh names
  # the fix on a Debian 11 machine; in this throwaway chroot it is applied (the debs are in now).
  in_chroot bash /build/visual_servoing_tesse/scripts/fix_ros_isalive.sh
  for target in "${targets[@]}"; do
    say "make $target in the chroot"
    t=$SECONDS
    trc=0
    in_chroot bash -c "cd /build/visual_servoing_tesse && make $target" || trc=$?
    took "make $target (exit $trc)" "$t"
    [ $rc -ne 0 ] || rc=$trc
  done
fi
took "finished, exit $rc, in all" "$start"
exit $rc
