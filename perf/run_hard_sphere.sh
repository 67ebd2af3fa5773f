#!/usr/bin/env bash
# Hard-sphere benchmark (docs/performance.md): collisions per
# second of the serial reference (its default calendar search, and the
# tournament tree beside it) and of the cell-parallel processor
# (2 slabs), on 1 and 2 OpenMP threads, back to back in one run,
# for the 2-D dense disc gas (40,000 discs) and the 3-D flat bed (14,000
# spheres); prints a table against the targets (docs/performance.md).
#
#   perf/run_hard_sphere.sh                  # the openmp preset's build (build/openmp)
#   REPEAT=3 STEPS=100 perf/run_hard_sphere.sh
#
# Environment: BUILD_DIR (build/openmp), STEPS (50 timed steps after 10
# warm-up steps), REPEAT (1: each figure is the best of REPEAT runs),
# REGIONS (2). Results also go to perf/results/hard_sphere.jsonl.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
BUILD_DIR=${BUILD_DIR:-build/openmp}
STEPS=${STEPS:-50}
REPEAT=${REPEAT:-1}
REGIONS=${REGIONS:-2}
export OMP_PROC_BIND=spread OMP_PLACES=threads
. perf/common.sh
perf_build bench_hard_sphere
BENCH="$BUILD_DIR/bench_hard_sphere"
echo "git $(git rev-parse --short HEAD), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"

declare -A best
for rep in $(seq "$REPEAT"); do
  for th in 1 2; do
    for sys in 2d 3d; do
      for cfg in calendar tree parallel; do
        line=$(OMP_NUM_THREADS=$th "$BENCH" 40000 "$STEPS" default "$sys" "$cfg" "$REGIONS" 2>/dev/null |
               grep -E "^hard_sphere_(gas_2d|flat_bed_3d) +search" | head -1)
        rate=$(awk '{for (i = 1; i < NF; ++i) if ($(i + 1) == "collisions/s") print $i}' <<<"$line")
        key="$sys $cfg $th"
        if [[ -z "${best[$key]:-}" ]] || awk -v a="$rate" -v b="${best[$key]}" 'BEGIN { exit !(a > b) }'; then
          best[$key]=$rate
        fi
      done
    done
  done
done

printf '\n%-4s %-24s %12s %12s %8s\n' dim processor "1 thread" "2 threads" "2T/1T"
for sys in 2d 3d; do
  for cfg in calendar tree parallel; do
    a=${best["$sys $cfg 1"]}
    b=${best["$sys $cfg 2"]}
    case $cfg in
      calendar) name="serial ref. (calendar)" ;;
      tree) name="serial ref. (tree)" ;;
      *) name="parallel ($REGIONS slabs)" ;;
    esac
    printf '%-4s %-24s %12s %12s %8.2f\n' "$sys" "$name" "$a" "$b" "$(awk -v a="$a" -v b="$b" 'BEGIN { print b / a }')"
  done
  p2=${best["$sys parallel 2"]}
  s1=${best["$sys calendar 1"]}
  s2=${best["$sys calendar 2"]}
  printf '     parallel 2T / serial reference (calendar) 1T: %.2f, / its 2T: %.2f\n' \
    "$(awk -v a="$p2" -v b="$s1" 'BEGIN { print a / b }')" "$(awk -v a="$p2" -v b="$s2" 'BEGIN { print a / b }')"
done
p2=${best["2d parallel 2"]}
echo
echo "targets (2-D gas): >= 2.5e6 collisions/s on 2 threads: $(awk -v a="$p2" 'BEGIN { print (a >= 2.5e6 ? "met" : "NOT met") }') ($p2);" \
     "parallel speed-up >= 1.5x over the serial reference: $(awk -v a="$p2" -v b="${best["2d calendar 1"]}" -v c="${best["2d tree 1"]}" 'BEGIN { printf "%s (%.2fx its 1-thread figure with the calendar search; %.2fx the tree search'"'"'s)", (a / b >= 1.5 ? "met" : "NOT met"), a / b, a / c }')"
