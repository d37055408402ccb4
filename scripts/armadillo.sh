#!/usr/bin/env bash
# The multi-material Stanford armadillo of the paper's Figure 13 (data/small/armadillo): installs what
# is missing, builds, runs the pipeline (2.5 mm voxels, 10^3 samples each, about 15,000 elements) and
# lets it sag under gravity on its rigid feet (gravity.json, 200 ms); prints the Table 2 summary.
# Pictures and report.html are in work/armadillo/report/.
set -euo pipefail
cd "$(dirname "$0")/.."
case "${1:-}" in -h|--help) sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;; esac
bash scripts/install-deps.sh
bash scripts/build.sh
work=work/armadillo
pipelines/hexflesh run data/small/armadillo/model.yaml --work "$work" --scenario data/small/armadillo/gravity.json
echo
cat "$work/summary.md"
echo
grep -E "simulated .* steps" "$work/logs/simulate.log" || tail -3 "$work/logs/simulate.log"
echo "pictures and report: $work/report/report.html"
