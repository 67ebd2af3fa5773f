#!/usr/bin/env bash
# Soft-sphere benchmark (docs/performance.md): dpm on 1 and 2
# OpenMP threads and LAMMPS (gran/hooke/history, 2 MPI ranks, processors
# 2 1 1) on the identical settled bed, 2-D and 3-D; prints a table against
# the targets.
#
#   perf/run_soft_sphere.sh            # builds build/perf if needed, runs 2-D and 3-D
#   DIMS=2 REPEAT=3 perf/run_soft_sphere.sh
#   NATIVE=0 perf/run_soft_sphere.sh   # the portable build (DPM_NATIVE=OFF), in build/perf
#
# Environment: NATIVE (1: DPM_NATIVE=ON as the openmp preset; 0: portable), BUILD_DIR (default build/perf or build/perf-native), DIMS ("2 3"), SUBSTEPS (5000),
# REPEAT (1: each figure is the best of REPEAT runs), LMP (lmp), MPIRUN (mpirun),
# NO_LAMMPS=1 (skip LAMMPS). Results: perf/results/soft_sphere.jsonl (one line
# per dpm run, and one per LAMMPS run), logs in perf/results/.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
NATIVE=${NATIVE:-1}
if [[ $NATIVE == 1 ]]; then BUILD_DIR=${BUILD_DIR:-build/perf-native}; else BUILD_DIR=${BUILD_DIR:-build/perf}; fi
DIMS=${DIMS:-"2 3"}
SUBSTEPS=${SUBSTEPS:-5000}
REPEAT=${REPEAT:-1}
LMP=${LMP:-lmp}
MPIRUN=${MPIRUN:-mpirun}
RES=perf/results
mkdir -p "$RES"
export OMP_PROC_BIND=spread OMP_PLACES=threads

if [[ ! -x "$BUILD_DIR/bench_soft_sphere" ]] || [[ -n "${REBUILD:-}" ]]; then
  [[ -f "$BUILD_DIR/CMakeCache.txt" ]] ||
    cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DKokkos_ROOT="$ROOT/.cache/kokkos" \
      -DDPM_NATIVE=$([[ $NATIVE == 1 ]] && echo ON || echo OFF) >/dev/null
fi
cmake --build "$BUILD_DIR" --target bench_soft_sphere -j2 >/dev/null
BENCH="$BUILD_DIR/bench_soft_sphere"

have_lammps=1
if [[ -n "${NO_LAMMPS:-}" ]] || ! command -v "$LMP" >/dev/null || ! command -v "$MPIRUN" >/dev/null; then
  have_lammps=0
  [[ -n "${NO_LAMMPS:-}" ]] || echo "note: $LMP or $MPIRUN missing (Debian: apt-get install lammps openmpi-bin); LAMMPS skipped" >&2
fi
MPI_FLAGS=()
if "$MPIRUN" --version 2>/dev/null | grep -qi "open mpi"; then
  MPI_FLAGS=(--bind-to core --map-by core)
  [[ $(id -u) == 0 ]] && MPI_FLAGS+=(--allow-run-as-root)
fi

echo "# $(date -u +%FT%TZ)  $(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
echo "# git $(git rev-parse --short=12 HEAD 2>/dev/null || echo unknown)$(git diff --quiet HEAD -- core kernels 2>/dev/null || echo ' (core/kernels modified)')"
echo "# load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# dpm build: $BUILD_DIR, DPM_NATIVE=$(grep -s '^DPM_NATIVE:' "$BUILD_DIR/CMakeCache.txt" | cut -d= -f2)"

best() {  # best() FIELD LOGS...: the largest value of "FIELD: value" over the logs
  local f=$1; shift
  grep -h "^$f:" "$@" | awk '{print $2}' | sort -g | tail -1
}

declare -A R
for dim in $DIMS; do
  # settle (or reuse the cached bed) and write the LAMMPS data file
  data="$RES/bed_${dim}d.data"
  "$BENCH" --dim "$dim" --threads 1 --substeps 100 --warmup 0 --write-lammps "$data" \
    --json "$RES/prepare.jsonl" >"$RES/prepare_${dim}d.log"
  logs1=() logs2=() logsl=()
  for rep in $(seq "$REPEAT"); do
    for t in 1 2; do
      log="$RES/dpm_${dim}d_${t}t_$rep.log"
      "$BENCH" --dim "$dim" --threads "$t" --substeps "$SUBSTEPS" --label run_soft_sphere >"$log"
      [[ $t == 1 ]] && logs1+=("$log") || logs2+=("$log")
    done
    if [[ $have_lammps == 1 ]]; then
      log="$RES/lammps_${dim}d_$rep.log"
      OMP_NUM_THREADS=1 "$MPIRUN" "${MPI_FLAGS[@]}" -np 2 "$LMP" -in "perf/lammps/in.soft_sphere_${dim}d" \
        -var data "$data" -var steps "$SUBSTEPS" -log none -echo none -nocite >"$log" 2>&1
      # "Loop time of T on 2 procs for S steps with N atoms"
      awk -v dim="$dim" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" '
        /^Loop time of/ { t = $4; s = $9; n = $12 }
        /^Per MPI rank memory allocation/ { mem = $(NF-3) }
        END { if (t > 0) {
          printf "lammps-particle-substeps/s: %.6g\nlammps-bytes/particle: %.4g\n", n * s / t, 2 * mem * 1048576 / n
          printf "{\"bench\": \"soft_sphere_lammps\", \"dim\": %d, \"ranks\": 2, \"particles\": %d, \"substeps\": %d, \"wall_s\": %.6g, \"particle_substeps_per_s\": %.6g, \"bytes_per_particle\": %.4g, \"load_average\": \"%s\", \"time\": %d}\n", dim, n, s, t, n * s / t, 2 * mem * 1048576 / n, load, systime() > "/dev/stderr" } }
      ' "$log" >>"$log" 2>>"$RES/soft_sphere.jsonl"
      grep -q "^lammps-particle-substeps/s:" "$log" || { echo "LAMMPS failed, see $log" >&2; tail -5 "$log" >&2; }
      logsl+=("$log")
    fi
  done
  R[$dim,n]=$(grep -h "^particles:" "${logs2[0]}" | awk '{print $2}')
  R[$dim,rebuilds]=$(grep -h "^list rebuilds" "${logs2[0]}" | awk '{print $NF}')
  R[$dim,1]=$(best particle-substeps/s "${logs1[@]}")
  R[$dim,2]=$(best particle-substeps/s "${logs2[@]}")
  R[$dim,bpp]=$(grep -h "^bytes/particle:" "${logs2[0]}" | awk '{print $2}')
  R[$dim,rss]=$(grep -h "^bytes/particle:" "${logs2[0]}" | awk '{print $NF}')
  R[$dim,l]=$([[ $have_lammps == 1 ]] && best lammps-particle-substeps/s "${logsl[@]}" || echo nan)
  R[$dim,lbpp]=$([[ $have_lammps == 1 ]] && grep -h "^lammps-bytes/particle:" "${logsl[0]}" | awk '{print $2}' || echo nan)
  R[$dim,stages]=$(grep -h "^stages" "${logs2[0]}" | sed 's/^stages (timed part)://')
done

echo "# load average at end: $(cut -d' ' -f1-3 /proc/loadavg); best of $REPEAT run(s), $SUBSTEPS contact sub-steps each"
printf '%-4s %8s %12s %12s %12s %10s %10s %9s %9s %9s %8s\n' dim particles "dpm 1T" "dpm 2T" "LAMMPS 2r" \
  "2T/LAMMPS" "2T/1T" "B/part" "RSS B/p" "LAMMPS B/p" rebuilds
for dim in $DIMS; do
  printf '%-4s %8s %12.4g %12.4g %12.4g %10.3f %10.3f %9.1f %9.1f %9.1f %8s\n' "${dim}-D" "${R[$dim,n]}" \
    "${R[$dim,1]}" "${R[$dim,2]}" "${R[$dim,l]}" \
    "$(awk -v a="${R[$dim,2]}" -v b="${R[$dim,l]}" 'BEGIN{print (b > 0 ? a / b : "nan")}')" \
    "$(awk -v a="${R[$dim,2]}" -v b="${R[$dim,1]}" 'BEGIN{print a / b}')" \
    "${R[$dim,bpp]}" "${R[$dim,rss]}" "${R[$dim,lbpp]}" "${R[$dim,rebuilds]}"
done
echo "targets (2-D): dpm 2T >= 3.1e7 particle-substeps/s, 2T/LAMMPS >= 2.0 (2 x the 1.57e7 LAMMPS reference), 2T/1T >= 1.7, <= 400 B/particle"
if [[ " $DIMS " == *" 2 "* ]]; then
  awk -v r="${R[2,2]}" -v l="${R[2,l]}" -v s1="${R[2,1]}" -v b="${R[2,bpp]}" 'BEGIN {
    printf "2-D: throughput %s, vs LAMMPS %s, speed-up %s, memory %s\n",
      (r >= 3.1e7 ? "PASS" : "FAIL"), (l > 0 ? (r / l >= 2.0 ? "PASS" : "FAIL") : "n/a"),
      (r / s1 >= 1.7 ? "PASS" : "FAIL"), (b <= 400 ? "PASS" : "FAIL") }'
fi
for dim in $DIMS; do echo "stages ${dim}-D, 2 threads:${R[$dim,stages]}"; done
