#!/usr/bin/env bash
# Soft-sphere benchmark (docs/performance.md): dpm on 1 and 2
# OpenMP threads and LAMMPS (gran/hooke/history, RANKS MPI ranks, cut along
# x) on the identical settled bed, 2-D and 3-D, at each particle count of
# COUNTS; prints a table against the targets.
#
#   perf/run_soft_sphere.sh            # builds build/perf if needed, runs 2-D and 3-D
#   DIMS=2 REPEAT=3 perf/run_soft_sphere.sh
#   NATIVE=0 perf/run_soft_sphere.sh   # the portable build (DPM_NATIVE=OFF), in build/perf
#   COUNTS="2400 10000 45000 180000" RANKS="1 2" perf/run_soft_sphere.sh   # the sweep over N
#
# Environment: NATIVE (1: DPM_NATIVE=ON as the openmp preset; 0: portable), BUILD_DIR (default build/perf or build/perf-native), DIMS ("2 3"),
# COUNTS (particles, "45000"; another N runs the same work, SUBSTEPS x 45,000 / N
# sub-steps within 1,000..40,000), RANKS (LAMMPS MPI ranks, "2"), SUBSTEPS (5000),
# REPEAT (1: each figure is the best of REPEAT runs), LMP (lmp), MPIRUN (mpirun),
# NO_LAMMPS=1 (skip LAMMPS). Results: perf/results/soft_sphere.jsonl (one line
# per dpm run, and one per LAMMPS run), logs in perf/results/.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
NATIVE=${NATIVE:-1}
if [[ $NATIVE == 1 ]]; then BUILD_DIR=${BUILD_DIR:-build/perf-native}; else BUILD_DIR=${BUILD_DIR:-build/perf}; fi
DIMS=${DIMS:-"2 3"}
COUNTS=${COUNTS:-45000}
RANKS=${RANKS:-2}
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

# sub-steps of a run at N particles: SUBSTEPS at the 45,000 of the reference
# bed, else the same work (SUBSTEPS x 45,000 / N), between 1,000 and 40,000
substeps_for() {
  local n=$1
  if [[ $n == 45000 ]]; then echo "$SUBSTEPS"; return; fi
  awk -v s="$SUBSTEPS" -v n="$n" 'BEGIN { k = int(s * 45000 / n + 0.5); if (k < 1000) k = 1000; if (k > 40000) k = 40000; print k }'
}

declare -A R
for dim in $DIMS; do
 for count in $COUNTS; do
  steps=$(substeps_for "$count")
  tag="${dim}d_${count}"
  # settle (or reuse the cached bed) and write the LAMMPS data file
  data="$RES/bed_${tag}.data"
  "$BENCH" --dim "$dim" --count "$count" --threads 2 --substeps 100 --warmup 0 --write-lammps "$data" \
    --json "$RES/prepare.jsonl" >"$RES/prepare_${tag}.log"
  logs1=() logs2=()
  declare -A logsl=()
  for rep in $(seq "$REPEAT"); do
    for t in 1 2; do
      log="$RES/dpm_${tag}_${t}t_$rep.log"
      "$BENCH" --dim "$dim" --count "$count" --threads "$t" --substeps "$steps" --label run_soft_sphere >"$log"
      [[ $t == 1 ]] && logs1+=("$log") || logs2+=("$log")
    done
    if [[ $have_lammps == 1 ]]; then
      for ranks in $RANKS; do
        log="$RES/lammps_${tag}_${ranks}r_$rep.log"
        OMP_NUM_THREADS=1 "$MPIRUN" "${MPI_FLAGS[@]}" -np "$ranks" "$LMP" -in "perf/lammps/in.soft_sphere_${dim}d" \
          -var data "$data" -var steps "$steps" -var px "$ranks" -log none -echo none -nocite >"$log" 2>&1
        # "Loop time of T on R procs for S steps with N atoms"
        awk -v dim="$dim" -v ranks="$ranks" -v load="$(cut -d' ' -f1-3 /proc/loadavg)" '
          /^Loop time of/ { t = $4; s = $9; n = $12 }
          /^Per MPI rank memory allocation/ { mem = $(NF-3) }
          END { if (t > 0) {
            printf "lammps-particle-substeps/s: %.6g\nlammps-bytes/particle: %.4g\n", n * s / t, ranks * mem * 1048576 / n
            printf "{\"bench\": \"soft_sphere_lammps\", \"dim\": %d, \"ranks\": %d, \"particles\": %d, \"substeps\": %d, \"wall_s\": %.6g, \"particle_substeps_per_s\": %.6g, \"bytes_per_particle\": %.4g, \"load_average\": \"%s\", \"time\": %d}\n", dim, ranks, n, s, t, n * s / t, ranks * mem * 1048576 / n, load, systime() > "/dev/stderr" } }
        ' "$log" >>"$log" 2>>"$RES/soft_sphere.jsonl"
        grep -q "^lammps-particle-substeps/s:" "$log" || { echo "LAMMPS failed, see $log" >&2; tail -5 "$log" >&2; }
        logsl[$ranks]="${logsl[$ranks]:-} $log"
      done
    fi
  done
  k="$dim,$count"
  R[$k,steps]=$steps
  R[$k,n]=$(grep -h "^particles:" "${logs2[0]}" | awk '{print $2}')
  R[$k,rebuilds]=$(grep -h "^list rebuilds" "${logs2[0]}" | awk '{print $NF}')
  R[$k,1]=$(best particle-substeps/s "${logs1[@]}")
  R[$k,2]=$(best particle-substeps/s "${logs2[@]}")
  R[$k,bpp]=$(grep -h "^bytes/particle:" "${logs2[0]}" | awk '{print $2}')
  R[$k,rss]=$(grep -h "^bytes/particle:" "${logs2[0]}" | awk '{print $NF}')
  for ranks in 1 2; do
    if [[ $have_lammps == 1 && -n "${logsl[$ranks]:-}" ]]; then
      # shellcheck disable=SC2086
      R[$k,l$ranks]=$(best lammps-particle-substeps/s ${logsl[$ranks]})
      R[$k,lbpp]=$(grep -h "^lammps-bytes/particle:" ${logsl[$ranks]} | head -1 | awk '{print $2}')
    else
      R[$k,l$ranks]=nan
      R[$k,lbpp]=${R[$k,lbpp]:-nan}
    fi
  done
  R[$k,stages]=$(grep -h "^stages" "${logs2[0]}" | sed 's/^stages (timed part)://')
  unset logsl
 done
done

ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a + 0 > 0 && b + 0 > 0) printf "%.3f", a / b; else printf "nan" }'; }
echo "# load average at end: $(cut -d' ' -f1-3 /proc/loadavg); best of $REPEAT run(s); throughput in particle-substeps/s"
printf '%-4s %8s %7s %11s %11s %11s %11s %9s %9s %7s %9s %8s %8s %8s\n' dim particles substeps "dpm 1T" "dpm 2T" \
  "LAMMPS 1r" "LAMMPS 2r" "2T/L2r" "1T/L1r" "2T/1T" "cost/best" "B/part" "L B/p" rebuilds
for dim in $DIMS; do
  top=0
  for count in $COUNTS; do top=$(awk -v a="${R[$dim,$count,2]}" -v b="$top" 'BEGIN { print (a > b ? a : b) }'); done
  for count in $COUNTS; do
    k="$dim,$count"
    printf '%-4s %8s %7s %11.4g %11.4g %11.4g %11.4g %9s %9s %7s %9s %8.1f %8s %8s\n' "${dim}-D" "${R[$k,n]}" "${R[$k,steps]}" \
      "${R[$k,1]}" "${R[$k,2]}" "${R[$k,l1]}" "${R[$k,l2]}" "$(ratio "${R[$k,2]}" "${R[$k,l2]}")" \
      "$(ratio "${R[$k,1]}" "${R[$k,l1]}")" "$(ratio "${R[$k,2]}" "${R[$k,1]}")" "$(ratio "$top" "${R[$k,2]}")" \
      "${R[$k,bpp]}" "${R[$k,lbpp]}" "${R[$k,rebuilds]}"
  done
done
echo "cost/best: dpm's time per particle-substep on 2 threads over its best in the dimension (target <= 1.5);"
echo "targets (2-D, 45,000): dpm 2T >= 3.1e7 particle-substeps/s, 2T/LAMMPS 2r >= 2.0, 2T/1T >= 1.7, <= 400 B/particle; 2T/LAMMPS 2r >= 2 at every N"
if [[ " $DIMS " == *" 2 "* && " $COUNTS " == *" 45000 "* ]]; then
  awk -v r="${R[2,45000,2]}" -v l="${R[2,45000,l2]}" -v s1="${R[2,45000,1]}" -v b="${R[2,45000,bpp]}" 'BEGIN {
    printf "2-D 45,000: throughput %s, vs LAMMPS %s, speed-up %s, memory %s\n",
      (r >= 3.1e7 ? "PASS" : "FAIL"), (l > 0 ? (r / l >= 2.0 ? "PASS" : "FAIL") : "n/a"),
      (r / s1 >= 1.7 ? "PASS" : "FAIL"), (b <= 400 ? "PASS" : "FAIL") }'
fi
for dim in $DIMS; do for count in $COUNTS; do echo "stages ${dim}-D, $count, 2 threads:${R[$dim,$count,stages]}"; done; done
