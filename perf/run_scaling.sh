#!/usr/bin/env bash
# Scaling study (docs/performance.md): strong scaling over OpenMP threads of
#   - the soft-sphere sweep (bench_soft_sphere, 2-D, 45,000 particles),
#   - the hard-sphere parallel processor (bench_hard_sphere, 2-D gas of
#     40,000 discs, `regions` = threads; the serial reference on 1 thread),
#   - the homogeneous bed (cases/homogeneous_bed.toml, hard spheres) and the
#     bubble-injection bed (cases/bubble_injection.toml, lattice start, soft
#     spheres) through `dpm run`;
# and weak scaling over the particle count of the soft-sphere sweep on the
# largest thread count. Writes a table (CSV) and a plot of the efficiency.
#
#   perf/run_scaling.sh                               # threads 1 2 4 8 16 (up to nproc)
#   THREADS="1 2" COUNTS="2400 10000" perf/run_scaling.sh
#
# Environment: BUILD_DIR (build/openmp), THREADS ("1 2 4 8 16"; counts above
# nproc are left out), COUNTS ("2400 10000 45000": the weak-scaling particle
# counts; each new count settles its bed once, cached in perf/results/),
# SUBSTEPS (2000), HS_STEPS (30), HB_DURATION (0.2), BI_DURATION (0.01),
# RESULTS (perf/results/scaling). Strong-scaling efficiency = rate(T) / (T
# rate(1)); weak-scaling efficiency = the cost per particle-substep at the
# best count / the cost at N.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
THREADS=${THREADS:-"1 2 4 8 16"}
COUNTS=${COUNTS:-"2400 10000 45000"}
SUBSTEPS=${SUBSTEPS:-2000}
HS_STEPS=${HS_STEPS:-30}
HB_DURATION=${HB_DURATION:-0.2}
BI_DURATION=${BI_DURATION:-0.01}
RESULTS=${RESULTS:-perf/results/scaling}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_build dpm bench_soft_sphere bench_hard_sphere
mkdir -p "$RESULTS"
CSV="$RESULTS/scaling.csv"
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
cores=$(nproc)
echo "# git $(git rev-parse --short HEAD), $cores cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)" | tee "$CSV"
echo "study,case,threads,particles,rate,unit" | tee -a "$CSV"

wall_of() {  # wall_of CMD...: runs it, prints its wall seconds
  local start end
  start=$(date +%s.%N)
  "$@" >"$OUT/log.txt" 2>&1 || { echo "failed: $*" >&2; tail -5 "$OUT/log.txt" >&2; exit 1; }
  end=$(date +%s.%N)
  echo "$end - $start" | bc -l
}

LATTICE='particles.species.0.placement={kind="lattice", region=[0.0, 0.195, 0.0, 0.17], spacing=0.9e-3}'
# the thesis' background of 0.5 m/s, which the lattice carries (the scene's 0.3 m/s is for its settled bed)
BACKGROUND=(--set gas.boundaries.0.velocity=0.5 --set gas.boundaries.1.inactive_velocity=0.5 --set gas.boundaries.2.velocity=0.5)
max_t=1
for t in $THREADS; do
  ((t > cores)) && continue
  max_t=$t
  r=$("$BUILD_DIR/bench_soft_sphere" --dim 2 --threads "$t" --substeps "$SUBSTEPS" | awk '/^particle-substeps\/s:/ {print $2}')
  echo "strong,soft_sphere_2d,$t,45000,$r,particle-substeps/s" | tee -a "$CSV"
  if ((t == 1)); then
    cfg=calendar regions=2
  else
    cfg=parallel regions=$t
  fi
  r=$(OMP_NUM_THREADS=$t "$BUILD_DIR/bench_hard_sphere" 40000 "$HS_STEPS" default 2d "$cfg" "$regions" |
    grep -o "[0-9.e+]* collisions/s" | awk '{print $1}' | tail -1)
  echo "strong,hard_sphere_2d_$cfg,$t,40000,$r,collisions/s" | tee -a "$CSV"
  w=$(wall_of "$BUILD_DIR/dpm" run cases/homogeneous_bed.toml -q --threads "$t" --out "$OUT/o" \
    --set "scene.duration=$HB_DURATION" --set "time.output_interval=$HB_DURATION")
  echo "strong,homogeneous_bed,$t,2400,$(echo "$HB_DURATION / $w" | bc -l),simulated s per wall s" | tee -a "$CSV"
  w=$(wall_of "$BUILD_DIR/dpm" run cases/bubble_injection.toml -q --threads "$t" --out "$OUT/o" --set "$LATTICE" "${BACKGROUND[@]}" \
    --set "scene.duration=$BI_DURATION" --set "time.output_interval=$BI_DURATION")
  echo "strong,bubble_injection,$t,40000,$(echo "$BI_DURATION / $w" | bc -l),simulated s per wall s" | tee -a "$CSV"
done
for n in $COUNTS; do
  r=$("$BUILD_DIR/bench_soft_sphere" --dim 2 --threads "$max_t" --count "$n" --substeps "$SUBSTEPS" |
    awk '/^particle-substeps\/s:/ {print $2}')
  echo "weak,soft_sphere_2d,$max_t,$n,$r,particle-substeps/s" | tee -a "$CSV"
done

/usr/bin/python3 - "$CSV" "$RESULTS/scaling.png" <<'EOF'
import csv, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
strong, weak = {}, []
for r in rows:
    if r["study"] == "strong":
        case = "hard_sphere_2d" if r["case"].startswith("hard_sphere_2d") else r["case"]
        strong.setdefault(case, []).append((int(r["threads"]), float(r["rate"])))
    else:
        weak.append((int(r["particles"]), float(r["rate"])))
print("\nstrong scaling: efficiency = rate(T) / (T rate(1))")
for case, pts in strong.items():
    base = dict(pts).get(1)
    line = "  ".join(f"T={t}: {r / (t * base):.2f}" for t, r in pts) if base else "no 1-thread figure"
    print(f"  {case:20s} {line}")
if weak:
    best = max(r for _, r in weak)
    print("weak scaling (soft sphere): efficiency = rate(N) / best rate")
    print("  " + "  ".join(f"N={n}: {r / best:.2f}" for n, r in weak))
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib missing: no plot")
    sys.exit(0)
fig, ax = plt.subplots(1, 2, figsize=(10, 4))
for case, pts in strong.items():
    base = dict(pts).get(1)
    if base:
        ax[0].plot([t for t, _ in pts], [r / (t * base) for t, r in pts], "o-", label=case)
ax[0].set_xscale("log", base=2)
ax[0].set_xlabel("threads")
ax[0].set_ylabel("strong-scaling efficiency")
ax[0].set_ylim(0, 1.2)
ax[0].legend(fontsize=8)
if weak:
    best = max(r for _, r in weak)
    ax[1].plot([n for n, _ in weak], [r / best for _, r in weak], "o-")
ax[1].set_xscale("log")
ax[1].set_xlabel("particles (soft sphere, 2-D)")
ax[1].set_ylabel("weak-scaling efficiency (rate / best)")
ax[1].set_ylim(0, 1.2)
fig.tight_layout()
fig.savefig(sys.argv[2], dpi=120)
print(f"plot: {sys.argv[2]}")
EOF
