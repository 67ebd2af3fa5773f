#!/usr/bin/env bash
# PEPT bed benchmark (docs/performance.md; thesis ch. 8, cases/pept_bed.toml):
# wall seconds per simulated second of the bubbling bed and the share of
# each stage (the stage timers of the run summary). The bed is prepared by
# cases/pept_bed_prepare.toml (55 s on 2 threads), the run goes to WARMUP
# simulated seconds, stops there with a checkpoint (the fault injection of
# docs/output.md, as a Ctrl-C would), and the timed part is the resumed
# run's next MEASURE seconds: its own wall time and stages. The statistics
# and tracers of the scene are on from t = 0 (their cost is in the stages).
#
#   perf/run_pept.sh                                   # measured collisions, 2 s + 1 s, 2 threads (about 6 min)
#   VARIANT=ideal perf/run_pept.sh                     # e = 1, mu = 0
#   PROCESSOR=serial perf/run_pept.sh                  # the serial event processor on the same threads
#
# Environment: BUILD_DIR (build/openmp), DPM (another dpm binary), THREADS
# (2), VARIANT (measured | ideal), PROCESSOR (auto | serial | parallel),
# WARMUP (2 s), MEASURE (1 s). Results also go to perf/results/pept.jsonl.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
THREADS=${THREADS:-2}
VARIANT=${VARIANT:-measured}
PROCESSOR=${PROCESSOR:-auto}
WARMUP=${WARMUP:-2}
MEASURE=${MEASURE:-1}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_dpm
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
GIT=$(dpm_git "$DPM")
case "$VARIANT" in
  measured) SETS=() ;;
  ideal) SETS=(--set collisions.restitution=1.0 --set collisions.friction=0.0) ;;
  *) echo "VARIANT must be measured or ideal" >&2; exit 2 ;;
esac
case "$PROCESSOR" in
  auto | serial | parallel) ;;
  *) echo "PROCESSOR must be auto, serial or parallel" >&2; exit 2 ;;
esac
echo "dpm $DPM, git $GIT, $(nproc) cores, $THREADS threads, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
"$DPM" run cases/pept_bed_prepare.toml --threads "$THREADS" --out "$OUT/prepare" -q >"$OUT/prepare.log" 2>&1 ||
  { echo "the preparation failed:" >&2; tail -5 "$OUT/prepare.log" >&2; exit 1; }
TOTAL=$(python3 -c "print($WARMUP + $MEASURE)")
STOP=$(python3 -c "print(round($WARMUP / 1e-4))")
DPM_FAULT_SIGNAL_AT_STEP=$STOP "$DPM" run cases/pept_bed.toml --threads "$THREADS" --out "$OUT" -q \
  --set "particles.species.0.placement={kind=\"file\",file=\"$OUT/prepare/pept_bed_prepare.h5\",separate=true}" \
  --set "scene.duration=$TOTAL" --set "time.output_interval=$TOTAL" --set statistics.0.start=0.0 \
  --set tracers.start=0.0 --set "hard_sphere.processor=\"$PROCESSOR\"" "${SETS[@]}" >"$OUT/warmup.log" 2>&1 ||
  [[ $? == 130 ]] || { echo "the warm-up run failed:" >&2; tail -5 "$OUT/warmup.log" >&2; exit 1; }
start=$(date +%s.%N)
"$DPM" run --threads "$THREADS" --resume "$OUT/pept_bed.checkpoint.h5" >"$OUT/run.log" 2>&1 ||
  { echo "the timed run failed:" >&2; tail -5 "$OUT/run.log" >&2; exit 1; }
end=$(date +%s.%N)
/usr/bin/python3 - "$OUT/run.log" "$VARIANT" "$PROCESSOR" "$GIT" "$THREADS" "$start" "$end" <<'PY'
import json, re, sys
sys.path.insert(0, "perf")
from summary import read_summary
log, variant, processor, git, threads, start, end = sys.argv[1:8]
text = open(log).read()
s = read_summary(text)
wall = float(end) - float(start)
sim = s["simulated_s"]
total = sum(s["stages_s"].values())
share = {k: 100.0 * v / total for k, v in s["stages_s"].items()}
# the summary's throughput counts the resumed part: collisions per wall s
# times wall s per simulated s
th = re.search(r"throughput ([0-9.e+-]+) collisions/s .*, ([0-9.e+-]+) wall s per simulated s", text)
ran = re.search(r"event processor: (\w+)", text)  # (printed for "auto" only: a named one is the one that ran)
ran = ran.group(1) if ran else processor
per_sim = float(th.group(1)) * float(th.group(2)) if th else float("nan")
print(f"PEPT bed ({variant}, processor {processor}: {ran}): {sim:.3f} simulated s in "
      f"{wall:.1f} s: {wall / sim:.1f} wall s per simulated s; {per_sim:.3g} collisions per simulated s")
print("    stages: " + ", ".join(f"{k} {v:.1f} %" for k, v in sorted(share.items(), key=lambda kv: -kv[1])))
with open("perf/results/pept.jsonl", "a") as f:
    f.write(json.dumps({"variant": variant, "processor": processor, "ran": ran,
                        "threads": int(threads), "simulated_s": sim, "wall_s": wall,
                        "wall_per_simulated": wall / sim, "collisions_per_simulated_s": per_sim,
                        "stages_s": s["stages_s"], "git": git}) + "\n")
PY
