#!/usr/bin/env bash
# A real single-machine Slurm cluster: installs slurm-wlm and munge if missing, starts munged,
# slurmctld and slurmd on localhost, runs the skin block with 4 chunks through the Slurm profile,
# checks the merged tables and model.h5 against a local unchunked run, and shuts the cluster down.
# Needs root (it installs packages and starts daemons); elsewhere it says so and is skipped (77).
#
#   tests/pipeline/slurm_cluster_test.sh <source dir> <build dir>
set -euo pipefail
source_dir="$(realpath "$1")"
build_dir="$(realpath "$2")"
if [ "$(id -u)" -ne 0 ]; then
  echo "SKIPPED: the Slurm integration test needs root (it installs slurm-wlm and munge and starts their daemons)"
  exit 77
fi
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2> /dev/null | grep -q "install ok installed" ||
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends slurm-wlm munge
done

scratch="$(mktemp -d /tmp/hexflesh-slurm-XXXXXX)"
mkdir -p "$scratch/model"
source "$source_dir/pipelines/local-slurm.sh"
shutdown() {
  local_slurm_stop "$scratch/cluster"
  echo "slurm test cluster shut down; logs in $scratch/cluster/log"
}
trap shutdown EXIT
local_slurm_start "$scratch/cluster"

cp -r "$source_dir/data/small/skin_block/." "$scratch/model/"
driver=("$source_dir/pipelines/hexflesh" run "$scratch/model/model.yaml" --stages "$build_dir/stages" --steps 2)
start=$(date +%s%N)
"${driver[@]}" --work "$scratch/local" --cores 2
local_ms=$(( ($(date +%s%N) - start) / 1000000 ))
start=$(date +%s%N)
"${driver[@]}" --work "$scratch/slurm" --chunks 4 --profile slurm
slurm_ms=$(( ($(date +%s%N) - start) / 1000000 ))
logs="$scratch/slurm/.snakemake/slurm-logs"
jobs=$(ls "$logs" | wc -l)
echo "local unchunked: ${local_ms} ms; Slurm, 4 chunks: ${slurm_ms} ms in ${jobs} batch jobs"
# A chunk's four stages run as one group job (pipelines/Snakefile, group "chunk"): 4 of them, then
# 4 model parts, 4 merges, bind, the join (assemble), model.inp, simulate and, where hexflesh-report
# is built, the report.
groups=$(ls "$logs" | grep -c '^GROUP-' || true)
expected=$((4 + 4 + 4 + 4 + $(ls "$logs" | grep -c '^report-' || true)))
[ "$groups" -eq 4 ] && [ "$jobs" -eq "$expected" ] ||
  { echo "expected $expected Slurm jobs of which 4 group jobs of a chunk's stages, saw $jobs: $(ls "$logs" | tr '\n' ' ')"; exit 1; }
for table in elements.h5 materials.h5 fibres.h5 boundary.h5 binding.h5 model.h5; do
  h5diff "$scratch/local/$table" "$scratch/slurm/$table" || { echo "$table: the Slurm run differs from the local one"; exit 1; }
done
echo "the Slurm run's tables equal the local unchunked run's"
