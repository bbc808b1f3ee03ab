#!/usr/bin/env bash
# Runs every test/*.test with rostest (each starts its own roscore on a free port)
# and ends with one summary line: "rostest: N passed, N failed".
set -uo pipefail
dir=${1:-$(cd "$(dirname "$0")/../test" && pwd)}
pass=0; fail=0; failed=()
shopt -s nullglob
tests=("$dir"/*.test)
if [ ${#tests[@]} -eq 0 ]; then
  echo "rostest: no test files in $dir"; exit 1
fi
for t in "${tests[@]}"; do
  name=$(basename "$t")
  start=$SECONDS
  if out=$(rostest --text visual_servoing_tesse "$name" 2>&1); then
    pass=$((pass + 1)); echo "[rostest] PASS $name ($((SECONDS - start)) s)"
  else
    fail=$((fail + 1)); failed+=("$name"); echo "[rostest] FAIL $name ($((SECONDS - start)) s)"
    echo "$out" | tail -n 60 | sed 's/^/    /'
  fi
done
echo
echo "rostest: $pass passed, $fail failed"
[ $fail -eq 0 ]
