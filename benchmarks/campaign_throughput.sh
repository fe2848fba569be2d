#!/usr/bin/env bash
# Campaign throughput: runs per core-second of `ars campaign` on the Fig. 3 and Fig. 5
# scenarios over SEEDS seeds, on 1 process x 1 thread, 1 process x 2 threads, and 2 MPI ranks x
# 1 thread, REPS repetitions interleaved; medians of the wall time measured from outside (process
# start, MPI start-up, setup, runs, outputs and plots included). Prints the scaling 1 -> 2 and
# checks that the three output folders are byte-identical.
#
#   benchmarks/campaign_throughput.sh            (from the top of a checkout, after the build)
#   SEEDS=40 REPS=3 ARS=build/bin/ars OUT=build/bench-campaign benchmarks/campaign_throughput.sh
set -euo pipefail
ars=${ARS:-build/bin/ars}
seeds=${SEEDS:-40}
reps=${REPS:-3}
out=${OUT:-build/bench-campaign}
mpirun=${MPIRUN:-mpirun --oversubscribe --allow-run-as-root}
mkdir -p "$out"

median() { sort -g | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }

printf '%-26s %-22s %8s %10s %12s %9s\n' scenario mode runs "wall [s]" "runs/core-s" scaling
for sc in fig3_velocity_robust fig5_visual_servo_robust; do
  declare -A walls=()
  for rep in $(seq "$reps"); do
    for mode in one threads mpi; do
      dir="$out/$sc-$mode"
      case $mode in
        one) cmd=("$ars" campaign "scenarios/$sc.yaml" --seeds "$seeds" --out "$dir" --jobs 1 --quiet) ;;
        threads) cmd=("$ars" campaign "scenarios/$sc.yaml" --seeds "$seeds" --out "$dir" --jobs 2 --quiet) ;;
        mpi) cmd=($mpirun -np 2 "$ars" campaign "scenarios/$sc.yaml" --seeds "$seeds" --out "$dir" --jobs 1 --quiet) ;;
      esac
      t0=$(date +%s.%N)
      "${cmd[@]}" > "$out/$sc-$mode.stdout"
      t1=$(date +%s.%N)
      walls[$mode]+="$(echo "$t1 - $t0" | bc -l) "
    done
  done
  base=$(echo "${walls[one]}" | tr ' ' '\n' | grep . | median)
  for mode in one threads mpi; do
    w=$(echo "${walls[$mode]}" | tr ' ' '\n' | grep . | median)
    cores=$([ "$mode" = one ] && echo 1 || echo 2)
    label=$(case $mode in one) echo "1 process x 1 thread" ;; threads) echo "1 process x 2 threads" ;; mpi) echo "2 MPI ranks x 1 thread" ;; esac)
    printf '%-26s %-22s %8d %10.2f %12.3f %8.2fx\n' "$sc" "$label" "$seeds" "$w" \
      "$(echo "$seeds / ($w * $cores)" | bc -l)" "$(echo "$base / $w" | bc -l)"
  done
  for f in runs.csv summary.json journal.tsv; do
    cmp -s "$out/$sc-one/$f" "$out/$sc-threads/$f" && cmp -s "$out/$sc-one/$f" "$out/$sc-mpi/$f" ||
      { echo "campaign_throughput: $sc: $f differs between the modes" >&2; exit 1; }
  done
  grep "per run:" "$out/$sc-one.stdout" | sed "s/^ */$sc, 1 x 1: /"
  unset walls
done
echo "outputs byte-identical across the three modes (runs.csv, summary.json, journal.tsv)"
