#!/usr/bin/env bash
# Runs every test/*.test with rostest (each starts its own roscore on a free port)
# and ends with one summary line: "rostest: N passed, N failed". ROSTESTS="a.test b.test"
# runs only those (names in the directory).
# `rostest --text` exits 0 even when a test fails, so a test passes only when rostest
# exits 0, prints "RESULT: SUCCESS", and its output (every node's screen output) holds
# no Python "Traceback" (a node that crashed, or an exception in a callback or timer).
set -uo pipefail
dir=${1:-$(cd "$(dirname "$0")/../test" && pwd)}
pass=0; fail=0; failed=()
shopt -s nullglob
tests=("$dir"/*.test)
if [ -n "${ROSTESTS:-}" ]; then
  tests=()
  for name in $ROSTESTS; do
    [ -f "$dir/$name" ] || { echo "rostest: no $name in $dir"; exit 1; }
    tests+=("$dir/$name")
  done
fi
if [ ${#tests[@]} -eq 0 ]; then
  echo "rostest: no test files in $dir"; exit 1
fi
for t in "${tests[@]}"; do
  name=$(basename "$t")
  start=$SECONDS
  out=$(rostest --text visual_servoing_tesse "$name" 2>&1); rc=$?
  why=""
  if [ $rc -ne 0 ]; then why="rostest exit $rc"
  elif ! grep -q "RESULT: SUCCESS" <<<"$out"; then why="no RESULT: SUCCESS"
  elif grep -q "Traceback" <<<"$out"; then why="a Python traceback in the output"
  fi
  if [ -z "$why" ]; then
    pass=$((pass + 1)); echo "[rostest] PASS $name ($((SECONDS - start)) s)"
  else
    fail=$((fail + 1)); failed+=("$name")
    echo "[rostest] FAIL $name ($((SECONDS - start)) s): $why"
    if grep -q "Traceback" <<<"$out"; then
      grep -n -A 12 "Traceback" <<<"$out" | head -n 60 | sed 's/^/    /'
    fi
    echo "$out" | tail -n 60 | sed 's/^/    /'
  fi
done
echo
echo "rostest: $pass passed, $fail failed${failed:+ (${failed[*]})}"
[ $fail -eq 0 ]
