#!/usr/bin/env bash
# Sets up, builds and runs every test (gtest and rostest) of laam_correction, then prints
#   N passed, N failed
# as its last line and exits non-zero on any failure or build error.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:$PATH"

if ! "$ROOT/scripts/setup.sh"; then
  echo "0 passed, 1 failed"
  exit 1
fi
cd "$ROOT/laam_ws"
rm -rf build/test_results
echo "test: building and running tests"
if ! catkin_make -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
    run_tests -j"$(nproc)" > "$ROOT/laam_ws/test.log" 2>&1; then
  tail -40 "$ROOT/laam_ws/test.log"
  echo "test: building or running the tests failed (log: laam_ws/test.log)" >&2
  echo "0 passed, 1 failed"
  exit 1
fi
# The tree's formatting (.clang-format) is a test case of its own.
bash "$ROOT/scripts/format.sh" --check --junit build/test_results/laam_correction/clang_format.xml || true
# Show the failing and skipped tests' lines, then count every test case from the XML results.
grep -E "^\[ +(FAILED|SKIPPED) +\]" "$ROOT/laam_ws/test.log" || true
/usr/bin/python3 "$ROOT/scripts/count_results.py" build/test_results
