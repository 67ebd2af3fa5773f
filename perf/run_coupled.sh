#!/usr/bin/env bash
# Coupled-scene benchmark (docs/performance.md): wall seconds per
# simulated second of the thesis scenes with both particle models, and the
# share of each stage (the stage timers of the run summary), against the
# targets (docs/performance.md):
#   homogeneous bed (cases/homogeneous_bed.toml), hard spheres: faster than
#     real time (< 1 wall s per simulated s);
#   bubble injection (cases/bubble_injection.toml), 0.3 s with each model in
#     at most 60 s;
#   gas + coupling stages at most 15 % of the total.
#
#   perf/run_coupled.sh                         # build/openmp, 2 threads
#   HB_DURATION=1.0 BI_DURATION=0.3 THREADS=1 perf/run_coupled.sh
#
# Environment: BUILD_DIR (build/openmp), DPM (another dpm binary, e.g. an
# older build to compare with; BUILD_DIR is then not built), THREADS (2), HB_DURATION (0.5 s of
# the homogeneous bed, from its start), BI_DURATION (0.3 s of bubble
# injection; 0 skips it; needs the prepared bed, see the scene file),
# BI_SET (extra --set arguments for the bubble runs, e.g. the lattice start
# of docs/scenes.md that both models run:
#   BI_SET='particles.species.0.placement={kind="lattice", region=[0.0, 0.195, 0.0, 0.17], spacing=0.9e-3};hard_sphere.max_collisions_per_particle=100000'
# separated by ';'). The bubble runs keep the thesis' background of 0.5
# m/s (BI_BACKGROUND, applied before BI_SET), at which the figures of
# docs/performance.md were measured: at the scene's 0.3 m/s its bed rests,
# and the hard-sphere model stops there at the collision limit within
# 0.004 s (docs/scenes.md, "Chapter 5"). BI_BACKGROUND= runs the scene's
# own background.
# Results also go to perf/results/coupled.jsonl.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
THREADS=${THREADS:-2}
HB_DURATION=${HB_DURATION:-0.5}
BI_DURATION=${BI_DURATION:-0.3}
BI_BACKGROUND=${BI_BACKGROUND-gas.boundaries.0.velocity=0.5;gas.boundaries.1.inactive_velocity=0.5;gas.boundaries.2.velocity=0.5}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_dpm
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
GIT=$(dpm_git "$DPM")
echo "dpm $DPM, git $GIT, $(nproc) cores, $THREADS threads, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"

# one run: prints "scene model wall_s sim_s wall/sim gas% coupling% stages..."
run() {
  local scene=$1 model=$2 duration=$3 sets=${4:-}
  local log="$OUT/run.log"
  local extra=()
  if [[ -n "$sets" ]]; then
    IFS=';' read -r -a parts <<<"$sets"
    for part in "${parts[@]}"; do extra+=(--set "$part"); done
  fi
  "$DPM" run "$scene" --threads "$THREADS" --out "$OUT" --set "scene.duration=$duration" \
    --set "particles.model=\"$model\"" --set "time.output_interval=$duration" "${extra[@]}" >"$log" 2>&1 || {
    echo "$scene ($model): the run failed:" >&2
    tail -5 "$log" >&2
    return 0
  }
  /usr/bin/python3 - "$log" "$scene" "$model" "$duration" "$GIT" "$THREADS" <<'EOF'
import json, sys
sys.path.insert(0, "perf")
from summary import read_summary
log, scene, model, duration, git, threads = sys.argv[1:7]
summary = read_summary(open(log).read())
sim, wall, stages = summary["simulated_s"], summary["wall_s"], summary["stages_s"]
total = sum(stages.values())
share = {k: 100.0 * v / total for k, v in stages.items()}
gc = share.get("gas", 0.0) + share.get("coupling", 0.0)
print(f"{scene.split('/')[-1]:24s} {model:12s} {sim:6.3f} s in {wall:8.1f} s: {wall / sim:8.2f} wall s per simulated s;"
      f" gas {share.get('gas', 0):4.1f} %, coupling {share.get('coupling', 0):4.1f} % (together {gc:4.1f} %)")
print("    stages: " + ", ".join(f"{k} {v:.1f} %" for k, v in sorted(share.items(), key=lambda kv: -kv[1])))
with open("perf/results/coupled.jsonl", "a") as f:
    f.write(json.dumps({"scene": scene, "model": model, "threads": int(threads), "simulated_s": sim, "wall_s": wall,
                        "wall_per_simulated": wall / sim, "stages_s": stages, "git": git}) + "\n")
EOF
}

for model in hard-sphere soft-sphere; do run cases/homogeneous_bed.toml "$model" "$HB_DURATION"; done
if [[ "$BI_DURATION" != 0 ]]; then
  for model in hard-sphere soft-sphere; do run cases/bubble_injection.toml "$model" "$BI_DURATION" "${BI_BACKGROUND}${BI_BACKGROUND:+;}${BI_SET:-}"; done
fi
echo "targets: homogeneous bed (hard sphere) < 1 wall s per simulated s; bubble injection 0.3 s <= 60 s per model;"
echo "         gas + coupling <= 15 % of the total"
