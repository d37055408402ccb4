#!/usr/bin/env bash
# What writing frames costs a simulation (issue 20, item 5): the same run of hexflesh-simulate without
# frames (only the first and the last), with a frame every FRAME_EVERY ms written on the writer thread
# (the default), and with each frame written in line before the next step (--write-frames-inline).
# Prints the stepping loop's wall time (outputs included, from the run's summary line), the whole
# process's wall time, and each one's ratio to the run without frames (target: frames ≤ 1.2 ×).
#
#   bench/simulate/bench_frames.sh SIMULATE MODEL.h5 SCENARIO.json BACKEND DURATION_MS [FRAME_EVERY_MS] [WORK]
# DURATION_MS "scenario" keeps the scenario's duration.
set -euo pipefail
if [ $# -lt 5 ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 2
fi
simulate=$1 model=$2 scenario=$3 backend=$4 duration=$5 every=${6:-0.5}
work=${7:-$(mktemp -d)}
mkdir -p "$work"

run() {  # name, then options: prints "name loop_s process_s frames"
  local name=$1
  shift
  local start end log=$work/$name.log
  start=$(date +%s.%N)
  local length=()
  [ "$duration" != scenario ] && length=(--duration "$duration")
  "$simulate" --model "$model" --work "$work/$name" --scenario "$scenario" --backend "$backend" \
    "${length[@]}" "$@" > "$log" 2>&1
  end=$(date +%s.%N)
  local loop frames
  loop=$(sed -n 's/.* ms: \([0-9.]*\) s wall.*/\1/p' "$log" | tail -1)
  frames=$(sed -n 's/.*; \([0-9]*\) frames in .*/\1/p' "$log" | tail -1)
  echo "$name $loop $(awk "BEGIN { print $end - $start }") $frames"
}

echo "frames cost, $backend, $duration ms, $(basename "$model"), $(date -u +%Y-%m-%dT%H:%MZ)"
base=$(run none --frame-every 0)
thread=$(run thread --frame-every "$every")
inline=$(run inline --frame-every "$every" --write-frames-inline)
read -r _ base_loop base_process _ <<< "$base"
printf "| run | frames | loop s | loop × none | process s | process × none |\n|---|---|---|---|---|---|\n"
for line in "$base" "$thread" "$inline"; do
  read -r name loop process frames <<< "$line"
  awk -v n="$name" -v f="$frames" -v l="$loop" -v p="$process" -v bl="$base_loop" -v bp="$base_process" \
    'BEGIN { printf "| %s | %s | %.3f | %.2f | %.3f | %.2f |\n", n, f, l, l / bl, p, p / bp }'
done
# The writer thread writes the very files writing in line does.
if diff -r -q "$work/thread" "$work/inline" > /dev/null; then
  echo "thread and inline outputs: identical"
else
  echo "thread and inline outputs: DIFFER"
  exit 1
fi
