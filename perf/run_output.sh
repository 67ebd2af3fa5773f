#!/usr/bin/env bash
# Output cost benchmark (docs/performance.md): the homogeneous bed
# (cases/homogeneous_bed.toml, hard spheres, 2,400 particles, 15 x 25 gas
# cells) over DURATION simulated seconds, once with a snapshot every
# FINE seconds and once every COARSE seconds; prints the wall times, the
# file sizes, the bytes and the wall time per snapshot, and the ratio of the
# two runs against the target (at most 1.25 with 2,000 snapshots).
#
#   perf/run_output.sh                        # build/openmp, 2 threads, 2 s, 1 ms against 0.1 s
#   DURATION=0.5 THREADS=1 perf/run_output.sh
#
# Environment: BUILD_DIR (build/openmp), DPM (a dpm binary to time instead of
# BUILD_DIR's, which is then not built), THREADS (2), DURATION (2.0),
# FINE (0.001), COARSE (0.1), SCENE (cases/homogeneous_bed.toml), OUT (a
# temporary folder, removed at the end; the fine run's file is about
# 270 MB with the defaults).
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
THREADS=${THREADS:-2}
DURATION=${DURATION:-2.0}
FINE=${FINE:-0.001}
COARSE=${COARSE:-0.1}
SCENE=${SCENE:-cases/homogeneous_bed.toml}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_dpm
OUT=${OUT:-$(mktemp -d)}
trap 'rm -rf "$OUT"' EXIT
echo "dpm $DPM, git $(dpm_git "$DPM"), $(nproc) cores, $THREADS threads, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"

declare -A WALL SIZE SNAPS
for interval in "$COARSE" "$FINE"; do
  dir="$OUT/i_$interval"
  start=$(date +%s.%N)
  "$DPM" run "$SCENE" -q --threads "$THREADS" --out "$dir" --set "scene.duration=$DURATION" \
    --set "time.output_interval=$interval" --set 'scene.name="output_bench"' >"$OUT/log_$interval.txt" 2>&1 || {
    echo "the run with output_interval = $interval failed:" >&2
    tail -5 "$OUT/log_$interval.txt" >&2
    exit 1
  }
  end=$(date +%s.%N)
  WALL[$interval]=$(echo "$end - $start" | bc -l)
  SIZE[$interval]=$(($(stat -c %s "$dir/output_bench.h5") + $(stat -c %s "$dir/output_bench.xdmf")))
  SNAPS[$interval]=$(/usr/bin/python3 -c "import h5py, sys; print(int(h5py.File(sys.argv[1], 'r')['snapshots/count'][()]))" \
    "$dir/output_bench.h5")
  printf "%-28s interval %-7s %6d snapshots  wall %8.2f s  files %10d B  %9.0f B per snapshot\n" \
    "$(basename "$SCENE")" "$interval" "${SNAPS[$interval]}" "${WALL[$interval]}" "${SIZE[$interval]}" \
    "$(echo "${SIZE[$interval]} / ${SNAPS[$interval]}" | bc -l)"
done
ratio=$(echo "${WALL[$FINE]} / ${WALL[$COARSE]}" | bc -l)
per=$(echo "(${WALL[$FINE]} - ${WALL[$COARSE]}) / (${SNAPS[$FINE]} - ${SNAPS[$COARSE]}) * 1000" | bc -l)
printf "fine / coarse wall time: %.3f (target <= 1.25); %.3f ms of wall time per extra snapshot\n" "$ratio" "$per"
