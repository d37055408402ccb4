#!/usr/bin/env bash
# Runs a stage that takes no lock of its own (report) holding <FOLDER>/.<STAGE>.job.lock
# (flock), as the stages that use StageLock (common/util/StageLock.h) hold theirs: no two runs of the
# stage ever write one folder, even when a killed pipeline left one running (pipelines/README.md,
# "Resume"). A second run waits, saying for whom. The lock passes to the stage itself (exec keeps the
# descriptor open), so it is held exactly while the stage runs, and the kernel drops it when the stage
# dies. It is not the stage's own .<STAGE>.lock, which the stage, were it to take one, would then wait
# for forever. The file stays when the stage ends (no one is left to remove it), locked by nobody.
#   pipelines/with-lock.sh work/skin_block/report report hexflesh-report --work work/skin_block
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: with-lock.sh FOLDER STAGE COMMAND [ARGUMENTS...]" >&2; exit 2; }
folder="$1" stage="$2"
shift 2
mkdir -p -- "$folder"
lock="$folder/.$stage.job.lock"
exec 9<> "$lock"
if ! flock -n 9; then
  echo "with-lock.sh: waiting for the run of hexflesh-$stage (pid $(head -c 20 -- "$lock")) that is writing $folder" >&2
  flock 9
fi
printf '%s' "$$" > "$lock"  # the pid the stage keeps after the exec, for the message above
exec "$@"
