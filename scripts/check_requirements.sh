#!/usr/bin/env bash
# pip's own resolver on requirements.txt's pins for another Python (default 3.8), without
# installing anything: proves a Noetic (3.8) or Debian 11 (3.9) user's `pip install -r
# requirements.txt` resolves. Needs PyPI. Usage: scripts/check_requirements.sh [3.8] [python]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
pyver=${1:-3.8}
py=${2:-$root/.venv/bin/python}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$py" "$root/scripts/requirements_for.py" "$pyver" "$root/requirements.txt" > "$tmp/all.txt"
# pip resolves for another Python only from wheels (--only-binary=:all:); packages published
# as source only (pure Python without dependencies: imutils) are checked one by one, no deps.
sdist_only=(imutils)
pattern=$(IFS='|'; echo "^(${sdist_only[*]})==")
grep -Ev "$pattern" "$tmp/all.txt" > "$tmp/wheels.txt" || true
quiet() { grep -v "^WARNING: Location '.*' is ignored" || true; }
if ! "$py" -m pip install --disable-pip-version-check --dry-run --ignore-installed \
    --only-binary=:all: --python-version "$pyver" --target "$tmp/t" -r "$tmp/wheels.txt" \
    > "$tmp/log" 2>&1; then
  quiet < "$tmp/log" | cut -c1-400 | tail -n 5
  echo "[compat] pip cannot resolve requirements.txt for Python $pyver (above)"; exit 1
fi
grep "^Would install" "$tmp/log" | cut -c1-400 | sed "s/^/[compat] Python $pyver: /"
for pin in $(grep -E "$pattern" "$tmp/all.txt" || true); do
  if ! "$py" -m pip install --disable-pip-version-check --dry-run --ignore-installed --no-deps \
      --python-version "$pyver" --target "$tmp/t" "$pin" > "$tmp/log" 2>&1; then
    quiet < "$tmp/log" | tail -n 3
    echo "[compat] pip cannot install $pin for Python $pyver"; exit 1
  fi
done
echo "[compat] requirements.txt resolves for Python $pyver"
