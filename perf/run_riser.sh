#!/usr/bin/env bash
# Riser benchmark (docs/performance.md; thesis ch. 7, cases/riser.toml):
# wall seconds per simulated second of the riser once it is steady, and the
# share of each stage (the stage timers of the run summary). The run goes
# to WARMUP simulated seconds, stops there with a checkpoint (the fault
# injection of docs/output.md, as a Ctrl-C would), and the timed part is
# the resumed run's next MEASURE seconds: its own wall time and stages.
# Target (docs/performance.md): the non-ideal riser at most 2 min per
# simulated second on two cores.
#
#   perf/run_riser.sh                               # ideal, 4 s + 1 s, 2 threads
#   VARIANT=nonideal WARMUP=5 MEASURE=1 perf/run_riser.sh    # dpm's non-ideal riser is steady from 3 s (the thesis': > 30 s)
#
# Environment: BUILD_DIR (build/openmp), DPM (another dpm binary), THREADS
# (2), VARIANT (ideal | nonideal | walls: ideal particles, non-ideal walls),
# WARMUP (4 s: the ideal riser is steady from about 2.7 s), MEASURE (1 s).
# Results also go to perf/results/riser.jsonl.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
THREADS=${THREADS:-2}
VARIANT=${VARIANT:-ideal}
WARMUP=${WARMUP:-4}
MEASURE=${MEASURE:-1}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_dpm
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
GIT=$(dpm_git "$DPM")
case "$VARIANT" in
  ideal) SETS=() ;;
  nonideal) SETS=(--set collisions.restitution=0.94 --set collisions.friction=0.28
                  --set collisions.wall.restitution=0.94 --set collisions.wall.friction=0.28) ;;
  walls) SETS=(--set collisions.wall.restitution=0.94 --set collisions.wall.friction=0.28) ;;
  *) echo "VARIANT must be ideal, nonideal or walls" >&2; exit 2 ;;
esac
echo "dpm $DPM, git $GIT, $(nproc) cores, $THREADS threads, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"
TOTAL=$(python3 -c "print($WARMUP + $MEASURE)")
STOP=$(python3 -c "print(round($WARMUP / 1e-4))")
DPM_FAULT_SIGNAL_AT_STEP=$STOP "$DPM" run cases/riser.toml --threads "$THREADS" --out "$OUT" -q \
  --set "scene.duration=$TOTAL" --set "time.output_interval=$TOTAL" --set time.checkpoint_interval=0.0 \
  "${SETS[@]}" >"$OUT/warmup.log" 2>&1 || [[ $? == 130 ]] || { echo "the warm-up run failed:" >&2; tail -5 "$OUT/warmup.log" >&2; exit 1; }
start=$(date +%s.%N)
"$DPM" run --threads "$THREADS" --resume "$OUT" >"$OUT/run.log" 2>&1 || { echo "the timed run failed:" >&2; tail -5 "$OUT/run.log" >&2; exit 1; }
end=$(date +%s.%N)
/usr/bin/python3 - "$OUT/run.log" "$VARIANT" "$GIT" "$THREADS" "$start" "$end" <<'PY'
import json, re, sys
sys.path.insert(0, "perf")
from summary import read_summary
log, variant, git, threads, start, end = sys.argv[1:7]
text = open(log).read()
s = read_summary(text)
wall = float(end) - float(start)
sim = s["simulated_s"]
total = sum(s["stages_s"].values())
share = {k: 100.0 * v / total for k, v in s["stages_s"].items()}
n = re.search(r"open boundaries: (\d+) particles", text)
# the summary's throughput counts the resumed part: collisions per wall s
# times wall s per simulated s
th = re.search(r"throughput ([0-9.e+-]+) collisions/s .*, ([0-9.e+-]+) wall s per simulated s", text)
particles = int(n.group(1)) if n else -1
per_sim = float(th.group(1)) * float(th.group(2)) if th else float("nan")
print(f"riser ({variant}): {sim:.3f} simulated s in {wall:.1f} s: {wall / sim:.1f} wall s per simulated s; "
      f"{particles} particles at the end; {per_sim:.3g} collisions per simulated s")
print("    stages: " + ", ".join(f"{k} {v:.1f} %" for k, v in sorted(share.items(), key=lambda kv: -kv[1])))
with open("perf/results/riser.jsonl", "a") as f:
    f.write(json.dumps({"variant": variant, "threads": int(threads), "simulated_s": sim, "wall_s": wall,
                        "wall_per_simulated": wall / sim, "particles": particles,
                        "collisions_per_simulated_s": per_sim, "stages_s": s["stages_s"], "git": git}) + "\n")
PY
echo "target: the non-ideal riser <= 120 wall s per simulated s (docs/performance.md)"
