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
if [ -n "$label" ]; then
  ctest --output-on-failure --timeout 900 -j 2 -L "^${label}\$"
else
  ctest --output-on-failure --timeout 900 -j 2
fi
