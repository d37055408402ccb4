#!/usr/bin/env bash
# The whole test suite: installs what is missing, builds, and runs every test with ctest.
#   bash scripts/test.sh                  # every test
#   bash scripts/test.sh --label unit     # one kind: unit, stage, pipeline or example (tests/CMakeLists.txt)
set -euo pipefail
cd "$(dirname "$0")/.."
label=""
while [ $# -gt 0 ]; do
  case "$1" in
    --label)
      [ $# -ge 2 ] || { echo "test.sh: --label needs unit, stage, pipeline or example" >&2; exit 2; }
      label="$2"; shift 2 ;;
    -h|--help) sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "test.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
case "$label" in
  ""|unit|stage|pipeline|example) ;;
  *) echo "test.sh: no label '$label' (unit, stage, pipeline or example)" >&2; exit 2 ;;
esac
bash scripts/install-deps.sh
bash scripts/build.sh
cd build
status=0
if [ -n "$label" ]; then
  ctest --output-on-failure --timeout 900 -j 2 -L "^${label}\$" || status=$?
else
  ctest --output-on-failure --timeout 900 -j 2 || status=$?
fi
# What was skipped and why: GTEST_SKIP's message is the line after "<file>:<line>: Skipped".
log=Testing/Temporary/LastTest.log
if [ -f "$log" ]; then
  skipped=$(grep -c '^\[  SKIPPED \] .* ([0-9]* ms)$' "$log" || true)
  echo "test.sh: $skipped tests skipped"
  if [ "$skipped" -gt 0 ]; then
    grep -A1 ': Skipped$' "$log" | grep -v -e ': Skipped$' -e '^--$' | sort | uniq -c | sed 's/^ *\([0-9]*\) /  \1 x: /'
  fi
fi
exit "$status"
