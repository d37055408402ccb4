#!/usr/bin/env bash
# Pipeline.ARerunAfterTheDriverIsKilledWaitsForTheStageItLeftRunning (PipelineTest.cpp): runs the pipeline
# command given after --, SIGKILLs only its driver while STAGE runs, so that the stage is left an orphan,
# reruns the same command at once, and checks that the rerun's job of STAGE waits for the orphan:
#
#   1. wait until the first run's STAGE holds LOCK (its pid is in the file, written once it holds the
#      lock, and /proc/<pid>/comm is COMM), then SIGSTOP it: it keeps the lock for as long as this script
#      wants, which is what makes the rest deterministic;
#   2. SIGKILL the driver; a non-blocking flock on LOCK must fail (the orphan holds it);
#   3. start the rerun and wait until STAGE_LOG says "waiting for the run of hexflesh-STAGE (pid <orphan>)";
#      LOCK must still be taken;
#   4. SIGCONT the orphan and wait for the rerun, printing its exit status.
#
# The one timing assumption is that STAGE, once it holds its lock, runs longer than one 5 ms poll; if
# it does not, step 1 says so and exits 3. Prints "orphan <pid>", "rerun waited" and "rerun exit <status>";
# exits non-zero, saying why, where a step fails. The orphan is always continued on exit.
#
#   kill_driver.sh LOCK COMM STAGE STAGE_LOG FIRST_LOG RERUN_LOG -- COMMAND...
set -u
if [ $# -lt 8 ] || [ "$7" != -- ]; then
  echo "usage: kill_driver.sh LOCK COMM STAGE STAGE_LOG FIRST_LOG RERUN_LOG -- COMMAND..." >&2
  exit 2
fi
lock="$1" comm="$2" stage_name="$3" stage_log="$4" first_log="$5" rerun_log="$6"
shift 7
stage=
trap '[ -n "$stage" ] && kill -CONT "$stage" 2> /dev/null' EXIT

"$@" > "$first_log" 2>&1 &
driver=$!
while [ -z "$stage" ]; do
  kill -0 "$driver" 2> /dev/null || { echo "the first run ended before $comm held its lock $lock"; exit 3; }
  [ "$SECONDS" -lt 300 ] || { echo "no $comm held its lock $lock within 300 s"; exit 3; }
  pid=$(cat -- "$lock" 2> /dev/null || true)
  [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2> /dev/null)" = "$comm" ] && stage=$pid
  sleep 0.005
done
kill -STOP "$stage" || { echo "$comm (pid $stage) ended before it could be stopped"; exit 3; }
kill -KILL "$driver"
wait "$driver"
echo "orphan $stage"
flock -n "$lock" true && { echo "the orphan's lock $lock was free"; exit 4; }

"$@" > "$rerun_log" 2>&1 &
rerun=$!
until grep -qas "waiting for the run of hexflesh-$stage_name (pid $stage)" -- "$stage_log"; do
  kill -0 "$rerun" 2> /dev/null || { echo "the rerun ended without waiting for the orphan"; exit 5; }
  [ "$SECONDS" -lt 300 ] || { echo "the rerun's $stage_name did not wait for the orphan within 300 s"; exit 5; }
  sleep 0.05
done
flock -n "$lock" true && { echo "the lock $lock was free while the rerun's job waited"; exit 6; }
echo "rerun waited"
kill -CONT "$stage"
wait "$rerun"
echo "rerun exit $?"
