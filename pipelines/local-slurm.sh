# A one-machine Slurm cluster (munged, slurmctld, slurmd on localhost, with its own configuration,
# ports and state in a folder), for the integration test and the pipeline benchmark. Source it, then
#
#   local_slurm_start DIR    # starts the daemons, exports SLURM_CONF, waits for the node to be idle
#   local_slurm_stop DIR     # cancels every job and stops the daemons (safe to call twice)
#
# Needs root and the Debian packages slurm-wlm and munge. Finished jobs are recorded, one line each
# with their start and end times, in DIR/log/jobcomp.txt (Slurm's jobcomp/filetxt plugin).

local_slurm_start() {
  # slurm.conf takes the paths in double quotes (spaces, quotes ' and unicode are fine) and ends a line
  # at #: a folder holding ", #, \ or a line break cannot be written there.
  case "$1" in
    *[\"#\\$'\n\r']*)
      echo "local Slurm: the folder '$1' holds \", #, \\ or a line break, which slurm.conf cannot take" >&2
      return 1 ;;
  esac
  local dir
  dir="$(realpath -m -- "$1")"
  mkdir -p "$dir/etc" "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
  local host cpus memory
  host="$(hostname -s)"
  cpus="$(nproc)"
  memory=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
  cat > "$dir/etc/slurm.conf" <<CONF
ClusterName=hexflesh-local
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo="socket=$dir/munge/munge.socket"
SlurmUser=root
SlurmctldPort=16817
SlurmdPort=16818
StateSaveLocation="$dir/state"
SlurmdSpoolDir="$dir/spool"
SlurmctldPidFile="$dir/slurmctld.pid"
SlurmdPidFile="$dir/slurmd.pid"
SlurmctldLogFile="$dir/log/slurmctld.log"
SlurmdLogFile="$dir/log/slurmd.log"
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc="$dir/log/jobcomp.txt"
NodeName=$host CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF="$dir/etc/slurm.conf"
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed"
  slurmctld -f "$SLURM_CONF"
  slurmd -f "$SLURM_CONF"
  local _
  for _ in $(seq 60); do
    sinfo -h -o '%T' 2> /dev/null | grep -qE '^(idle|mixed)' && return 0
    sleep 1
  done
  echo "local Slurm: the node did not come up:" >&2
  sinfo >&2 || true
  cat "$dir/log/slurmd.log" >&2 || true
  return 1
}

local_slurm_stop() {
  local dir
  dir="$(realpath -m -- "$1")"
  scancel --full --quiet --user=root 2> /dev/null || true
  local daemon
  for daemon in slurmd slurmctld munged; do
    [ -f "$dir/$daemon.pid" ] && kill "$(cat "$dir/$daemon.pid")" 2> /dev/null || true
    rm -f "$dir/$daemon.pid"
  done
  sleep 1
}
