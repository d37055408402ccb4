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
conf="$scratch/etc"
mkdir -p "$conf" "$scratch/state" "$scratch/spool" "$scratch/log" "$scratch/munge" "$scratch/model"
host="$(hostname -s)"
cpus="$(nproc)"
memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
cat > "$conf/slurm.conf" <<CONF
ClusterName=hexflesh-test
SlurmctldHost=$host
AuthType=auth/munge
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation=$scratch/state
SlurmdSpoolDir=$scratch/spool
SlurmctldPidFile=$scratch/slurmctld.pid
SlurmdPidFile=$scratch/slurmd.pid
SlurmctldLogFile=$scratch/log/slurmctld.log
SlurmdLogFile=$scratch/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$conf/slurm.conf"

munge_key="$scratch/munge/munge.key"
dd if=/dev/urandom of="$munge_key" bs=1024 count=1 status=none
chmod 400 "$munge_key"
munge_socket="$scratch/munge/munge.socket"
shutdown() {
  set +e
  scancel --full --quiet --user=root 2> /dev/null
  [ -f "$scratch/slurmd.pid" ] && kill "$(cat "$scratch/slurmd.pid")"
  [ -f "$scratch/slurmctld.pid" ] && kill "$(cat "$scratch/slurmctld.pid")"
  [ -f "$scratch/munged.pid" ] && kill "$(cat "$scratch/munged.pid")"
  sleep 1
  echo "slurm test cluster shut down; logs in $scratch/log"
}
trap shutdown EXIT
munged --force --key-file="$munge_key" --socket="$munge_socket" --pid-file="$scratch/munged.pid" \
  --log-file="$scratch/log/munged.log" --seed-file="$scratch/munge/seed"
# Slurm's auth/munge plugin finds the daemon's socket through this option.
echo "AuthInfo=socket=$munge_socket" >> "$conf/slurm.conf"
slurmctld -f "$conf/slurm.conf"
slurmd -f "$conf/slurm.conf"
for _ in $(seq 60); do
  sinfo -h -o '%T' 2> /dev/null | grep -qE '^(idle|mixed)' && break
  sleep 1
done
sinfo -h -o '%T' | grep -qE '^(idle|mixed)' || { echo "the test cluster's node did not come up:"; sinfo; cat "$scratch/log/slurmd.log"; exit 1; }

cp -r "$source_dir/data/small/skin_block/." "$scratch/model/"
driver=("$source_dir/pipelines/hexflesh" run "$scratch/model/model.yaml" --stages "$build_dir/stages" --steps 2)
start=$(date +%s%N)
"${driver[@]}" --work "$scratch/local" --cores 2
local_ms=$(( ($(date +%s%N) - start) / 1000000 ))
start=$(date +%s%N)
"${driver[@]}" --work "$scratch/slurm" --chunks 4 --profile slurm
slurm_ms=$(( ($(date +%s%N) - start) / 1000000 ))
jobs=$(ls "$scratch/slurm/.snakemake/slurm-logs" | wc -l)
echo "local unchunked: ${local_ms} ms; Slurm, 4 chunks: ${slurm_ms} ms in ${jobs} batch jobs"
[ "$jobs" -ge 20 ] || { echo "expected at least 20 Slurm jobs (16 chunk jobs, 4 merges, bind, assemble, simulate), saw $jobs"; exit 1; }
for table in elements.h5 materials.h5 fibres.h5 boundary.h5 binding.h5 model.h5; do
  h5diff "$scratch/local/$table" "$scratch/slurm/$table" || { echo "$table: the Slurm run differs from the local one"; exit 1; }
done
echo "the Slurm run's tables equal the local unchunked run's"
