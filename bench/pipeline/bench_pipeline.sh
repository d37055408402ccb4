#!/usr/bin/env bash
# bench_pipeline.sh: the whole pipeline (pipelines/hexflesh run) as people run it (issue 8).
#
#   bench/pipeline/bench_pipeline.sh [--runs 3] [--build build] [--work /tmp/hexflesh-bench-pipeline] [--slurm]
#                                    [--generation]
#
# 1. The skin block locally, unchunked against 4 chunks, the simulation cut to 2 steps so that the
#    generation's fixed costs are what is compared (median wall of --runs fresh runs each).
#    With --generation instead: the generation alone (voxelise to assemble, model.h5 the target), on
#    the skin block and the face-scale scene, unchunked against 4 chunks, with the largest stage's
#    peak memory (issue 20, item 2).
# 2. With --slurm (root): the face-scale scene in 8 chunks through pipelines/profiles/slurm on a
#    one-machine Slurm cluster (pipelines/local-slurm.sh), every job's wall time and peak memory
#    (Snakemake's benchmark files), the same scene unchunked on one thread for the per-element costs,
#    and from both a projection of the generation's wall time for a 5-million-element face on 16 and
#    64 cluster nodes.
set -euo pipefail
source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
build_dir="$source_dir/build"
work=/tmp/hexflesh-bench-pipeline
runs=3
slurm=0
generation=0
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --build) build_dir="$(realpath "$2")"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --slurm) slurm=1; shift ;;
    --generation) generation=1; shift ;;
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench_pipeline.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
stages="$build_dir/stages"
[ -x "$stages/merge/hexflesh-merge" ] || { echo "bench_pipeline.sh: no stage executables in $stages (build first)" >&2; exit 2; }
rm -rf "$work"
mkdir -p "$work"

cpu="$(lscpu | sed -n 's/^Model name: *//p' | head -1)"
echo "pipeline benchmark; $cpu, $(nproc) cores, $(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1048576 )) GiB, $(date -u '+%Y-%m-%d %H:%M UTC')"
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"

run_ms() {  # run_ms WORK MODEL ARGS... [-- TARGET]: one fresh pipeline run, prints its wall milliseconds
  local out="$1" model="$2"; shift 2
  rm -rf "$out"
  local start=$(date +%s%N)
  "$source_dir/pipelines/hexflesh" run "$model" --work "$out" --stages "$stages" "$@" > "$out.log" 2>&1 ||
    { echo "pipeline run failed, see $out.log" >&2; tail -20 "$out.log" >&2; exit 1; }
  echo $(( ($(date +%s%N) - start) / 1000000 ))
}
median() { tr ' ' '\n' | sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
jobs_table() {  # jobs_table WORK: every job's wall time and peak memory, and their sum
  python3 - "$1" <<'PY'
import csv, glob, json, os, re, sys
work = sys.argv[1]

def stage_peak_mb(job):
    """The stage's own peak resident memory (its report), exact even for jobs shorter than the
    interval at which Snakemake samples memory."""
    chunk = re.fullmatch(r"(\w+)-chunk-(\d+)-of-(\d+)", job)
    path = (os.path.join(work, f"chunk-{chunk[2]}-of-{chunk[3]}", f"{chunk[1]}.report.json") if chunk
            else os.path.join(work, f"{job}.report.json"))
    if not os.path.isfile(path):
        return None
    return json.load(open(path)).get("peak_rss_bytes", 0) / 1e6

rows = []
for path in sorted(glob.glob(os.path.join(work, "benchmarks", "*.tsv"))):
    with open(path) as f:
        record = next(csv.DictReader(f, delimiter="\t"))
    name = os.path.basename(path)[:-4]
    rows.append((name, float(record["s"]), float(record["max_rss"]), stage_peak_mb(name)))
print("| job | wall s | peak MB (Snakemake's samples) | peak MB (the stage's report) |\n|---|---|---|---|")
for name, seconds, rss, own in rows:
    print(f"| {name} | {seconds:.2f} | {rss:.0f} | {'' if own is None else f'{own:.0f}'} |")
print(f"| all {len(rows)} jobs | {sum(r[1] for r in rows):.2f} (sum) | {max(r[2] for r in rows):.0f} (max) | "
      f"{max((r[3] or 0) for r in rows):.0f} (max) |")
PY
}

# 1. The skin block, locally.
cp -r "$source_dir/data/small/skin_block" "$work/skin_block"
skin="$work/skin_block/model.yaml"

write_face_scene() {  # writes the face-scale scene and a scenario beside it into $work/face; prints its model.yaml
  "$build_dir/bench/pipeline/bench_write_scene" --scene face --output "$work/face"
  cat > "$work/face/gravity.json" <<'JSON'
{"comment": "The face-scale scene under gravity (a stand-in loading: the benchmark runs 2 steps).",
 "duration": 1.0, "frameInterval": 1.0, "damping": 0.5, "gravity": [0, 0, -9.81e-3]}
JSON
}

if [ "$generation" = 1 ]; then
  face="$(write_face_scene)"
  peak_mb() {  # peak_mb WORK: the largest peak resident memory any stage of the run reported
    python3 -c 'import glob, json, sys; print(round(max(json.load(open(p)).get("peak_rss_bytes", 0) for p in glob.glob(sys.argv[1] + "/**/*.report.json", recursive=True)) / 1e6))' "$1"
  }
  echo
  echo "## Generation alone (voxelise to assemble), local, --cores 2, median of $runs"
  echo
  echo "| scene | unchunked s | 4 chunks s | overhead | runs (ms) | largest stage peak MB, unchunked / 4 chunks | targets |"
  echo "|---|---|---|---|---|---|---|"
  for scene in skin face; do
    model=$skin; [ "$scene" = face ] && model=$face
    whole=(); chunked=()
    for r in $(seq "$runs"); do
      whole+=("$(run_ms "$work/gen-$scene-whole" "$model" --cores 2 -- "$work/gen-$scene-whole/model.h5")")
      chunked+=("$(run_ms "$work/gen-$scene-4" "$model" --cores 2 --chunks 4 -- "$work/gen-$scene-4/model.h5")")
    done
    whole_ms=$(echo "${whole[*]}" | median)
    chunked_ms=$(echo "${chunked[*]}" | median)
    targets="overhead ≤ 15% $(awk "BEGIN {print ($chunked_ms <= 1.15 * $whole_ms) ? \"✓\" : \"✗\"}")"
    [ "$scene" = face ] && targets="$targets; unchunked ≤ 5 s $(awk "BEGIN {print ($whole_ms <= 5000) ? \"✓\" : \"✗\"}"), ≤ 600 MB"
    echo "| $scene | $(awk "BEGIN {printf \"%.2f\", $whole_ms / 1000}") | $(awk "BEGIN {printf \"%.2f\", $chunked_ms / 1000}") | $(awk "BEGIN {printf \"%+.0f%%\", 100 * ($chunked_ms / $whole_ms - 1)}") | ${whole[*]} / ${chunked[*]} | $(peak_mb "$work/gen-$scene-whole") / $(peak_mb "$work/gen-$scene-4") | $targets |"
  done
  for run in gen-face-whole gen-face-4; do
    echo
    echo "Jobs of the last $run run:"
    jobs_table "$work/$run"
  done
  exit 0
fi
whole=(); chunked=()
for r in $(seq "$runs"); do
  whole+=("$(run_ms "$work/skin-whole" "$skin" --steps 2 --cores 2)")
  chunked+=("$(run_ms "$work/skin-4" "$skin" --steps 2 --cores 2 --chunks 4)")
done
whole_ms=$(echo "${whole[*]}" | median)
chunked_ms=$(echo "${chunked[*]}" | median)
echo
echo "## Skin block, local, --cores 2, simulation cut to 2 steps (median of $runs; runs: unchunked ${whole[*]} ms, 4 chunks ${chunked[*]} ms)"
echo
echo "| run | wall s | overhead | target |"
echo "|---|---|---|---|"
echo "| unchunked | $(awk "BEGIN {printf \"%.2f\", $whole_ms / 1000}") | | |"
echo "| 4 chunks | $(awk "BEGIN {printf \"%.2f\", $chunked_ms / 1000}") | $(awk "BEGIN {printf \"%+.0f%%\", 100 * ($chunked_ms / $whole_ms - 1)}") | ≤ 15% $(awk "BEGIN {print ($chunked_ms <= 1.15 * $whole_ms) ? \"✓\" : \"✗\"}") |"
echo
echo "Jobs of the last unchunked run:"
jobs_table "$work/skin-whole"
echo
echo "Jobs of the last 4-chunk run:"
jobs_table "$work/skin-4"

[ "$slurm" = 1 ] || exit 0
if [ "$(id -u)" -ne 0 ]; then
  echo "bench_pipeline.sh: --slurm needs root (it starts munged, slurmctld and slurmd)" >&2
  exit 2
fi

# 2. The face-scale scene: unchunked on one thread, then 8 chunks through the local Slurm cluster.
face="$(write_face_scene)"
face_whole_ms=$(run_ms "$work/face-whole" "$face" --steps 2 --cores 1 --threads 1)
source "$source_dir/pipelines/local-slurm.sh"
trap 'local_slurm_stop "$work/cluster"' EXIT
local_slurm_start "$work/cluster"
face_slurm_ms=$(run_ms "$work/face-8" "$face" --steps 2 --chunks 8 --profile slurm)
local_slurm_stop "$work/cluster"
trap - EXIT
echo
echo "## Face-scale scene, 8 chunks on the one-machine Slurm cluster: $(awk "BEGIN {printf \"%.1f\", $face_slurm_ms / 1000}") s wall ($(nproc) cores; unchunked on 1 thread locally: $(awk "BEGIN {printf \"%.1f\", $face_whole_ms / 1000}") s)"
echo
jobs_table "$work/face-8"
echo
echo "Slurm's record of each batch job (jobcomp): queue wait and run time"
python3 - "$work/cluster/log/jobcomp.txt" <<'PY'
import datetime, statistics, sys
def when(text):
    return datetime.datetime.strptime(text, "%Y-%m-%dT%H:%M:%S")
waits, runs = [], []
for line in open(sys.argv[1]):
    fields = dict(item.split("=", 1) for item in line.split() if "=" in item)
    if "SubmitTime" in fields and "StartTime" in fields:
        waits.append((when(fields["StartTime"]) - when(fields["SubmitTime"])).total_seconds())
        runs.append((when(fields["EndTime"]) - when(fields["StartTime"])).total_seconds())
print(f"{len(runs)} jobs; queue wait median {statistics.median(waits):.0f} s, max {max(waits):.0f} s; "
      f"run median {statistics.median(runs):.0f} s, max {max(runs):.0f} s (whole seconds)")
PY

# 3. The projection.
python3 - "$work/face-whole" "$work/face-8" "$work/cluster/log/jobcomp.txt" <<'PY'
import csv, datetime, glob, json, os, statistics, sys
whole, chunked, jobcomp = sys.argv[1:4]

def seconds_and_mb(path):
    with open(path) as f:
        record = next(csv.DictReader(f, delimiter="\t"))
    return float(record["s"]), float(record["max_rss"])

def elements(folder):
    return json.load(open(os.path.join(folder, "voxelise.report.json")))["counts"]["elements"]

chunks = 8
E = elements(whole)
per_chunk = [elements(os.path.join(chunked, f"chunk-{k}-of-{chunks}")) for k in range(chunks)]
# Per chunked stage, cost = fixed + rate * elements, through the whole run's point (E) and the
# chunks' mean (both on one thread).
fits = {}
for stage in ["voxelise", "layers", "fibres", "boundary"]:
    t1, m1 = seconds_and_mb(os.path.join(whole, "benchmarks", f"{stage}.tsv"))
    tk = [seconds_and_mb(os.path.join(chunked, "benchmarks", f"{stage}-chunk-{k}-of-{chunks}.tsv")) for k in range(chunks)]
    e_mean = statistics.mean(per_chunk)
    t_mean = statistics.mean(t for t, _ in tk)
    m_mean = statistics.mean(m for _, m in tk)
    rate = (t1 - t_mean) / (E - e_mean)
    mem_rate = (m1 - m_mean) / (E - e_mean)
    fits[stage] = (t1 - rate * E, rate, m1 - mem_rate * E, mem_rate)
serial = {job: seconds_and_mb(os.path.join(chunked, "benchmarks", f"{job}.tsv"))
          for job in ["merge-voxelise", "merge-layers", "merge-fibres", "merge-boundary", "bind", "assemble"]}
# Each chunk's model part: one-thread cost = fixed + rate x the part's elements, fitted over the 8 parts.
part_elements = [json.load(open(os.path.join(chunked, f"chunk-{k}-of-{chunks}", "assemble.report.json")))["counts"]
                 ["part_elements"] for k in range(chunks)]
part_seconds = [seconds_and_mb(os.path.join(chunked, "benchmarks", f"assemble-chunk-{k}-of-{chunks}.tsv"))
                for k in range(chunks)]
part_rate = statistics.linear_regression(part_elements, [t for t, _ in part_seconds])
join_report = json.load(open(os.path.join(chunked, "assemble.report.json")))
join_phases = join_report["seconds"]
waits = []
for line in open(jobcomp):
    fields = dict(item.split("=", 1) for item in line.split() if "=" in item)
    if "SubmitTime" in fields:
        start = datetime.datetime.strptime(fields["StartTime"], "%Y-%m-%dT%H:%M:%S")
        waits.append((start - datetime.datetime.strptime(fields["SubmitTime"], "%Y-%m-%dT%H:%M:%S")).total_seconds())
target = 5_000_000
scale = target / E
start_s = statistics.median(waits) + 2.0
print(f"\n## Projection: a {target:,}-element face ({scale:.1f} x the face-scale scene's {E:,} elements)\n")
print("Per chunked stage, one-thread cost = fixed + rate x elements, fitted through the unchunked run and the")
print("8 chunks' mean: " + "; ".join(f"{s} {a:.2f} s + {b * 1e6:.2f} s/M elements, {am:.0f} MB + {bm * 1e6:.0f} MB/M"
                                  for s, (a, b, am, bm) in fits.items()))
print(f"Each chunk's model part: {part_rate.intercept:.2f} s + {part_rate.slope * 1e6:.2f} s/M elements (fitted over the 8 parts).")
print("The join (assemble --join) and bind run once; their measured times are scaled by the element ratio")
print("(an upper bound: the join maps runs and merges the sliding surface's level set, bind reads the chunks'")
print("element indices).")
print("Join phases measured: " + ", ".join(f"{k} {v:.2f} s" for k, v in join_phases.items()))
print("The critical path follows the DAG: a chunk's stages are one group job; then side by side each chunk's")
print("model part and bind (from the chunks' elements); then the join. The merges and model.inp are off it")
print("(they make the merged tables and the CalculiX deck beside the simulation). Every job level adds Slurm's")
print(f"job start: the local cluster's median queue wait ({statistics.median(waits):.0f} s) plus Snakemake's start in the job (about 2 s).\n")
print("| nodes | chunks | elements per chunk | voxelise chunk s | layers + fibres + boundary chunk s | model part s | bind s | join s | Slurm starts s | projected wall | chunk peak MB |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for nodes in (16, 64):
    e = target / nodes
    cost = {s: a + b * e for s, (a, b, _, _) in fits.items()}
    memory = max(am + bm * e for (_, _, am, bm) in fits.values())
    # One chunk per node; a node runs its chunk's layers, fibres and boundary jobs one after another.
    later = cost["layers"] + cost["fibres"] + cost["boundary"]
    part = part_rate.intercept + part_rate.slope * e
    bind = scale * serial["bind"][0]
    join = scale * serial["assemble"][0]
    starts = 3 * start_s
    wall = cost["voxelise"] + later + max(part, bind) + join + starts
    print(f"| {nodes} | {nodes} | {e:,.0f} | {cost['voxelise']:.1f} | {later:.1f} | {part:.1f} | {bind:.1f} | "
          f"{join:.1f} | {starts:.0f} | {wall:.0f} s ({wall / 60:.1f} min) | {memory:.0f} |")
PY
