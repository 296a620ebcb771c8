#!/usr/bin/env bash
# MPI ranks against OpenMP threads, and exact sums against double sums (issue 13), side by side
# on one machine, each case's runs back to back so they see the same machine state:
#   1 rank  x 1 thread, double sums      (the default)
#   1 rank  x 1 thread, exact sums       (--exact-sums: the cost of rank-count independence)
#   1 rank  x 2 threads, double sums
#   2 ranks x 1 thread  (exact sums, as every distributed run)
#   LIGGGHTS on 2 MPI ranks
#   STEPS=500 REPEAT=2 bash bench/mpi_vs_threads.sh
# Variables: SHARED, RUBBLE, STEPS (1000), REPEAT (1), CASES ("bed_200k drum_20k").
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"
STEPS=${STEPS:-1000}
CASES=${CASES:-bed_200k drum_20k}
need_rubble
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_WAIT_POLICY=PASSIVE
rate() { grep -o 'PS/s=[0-9.e+]*' | cut -d= -f2; }
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; rubble $(git rev-parse --short HEAD 2>/dev/null || echo '?'), STEPS=$STEPS"
printf '%-10s %-4s %12s %12s %12s %12s %12s\n' case rep "1x1 double" "1x1 exact" "1x2 double" "2x1 MPI" "LIGGGHTS np2"
for c in $CASES; do
  bed="$SHARED/bench/beds/$c.xyz.gz"
  kind=bed; [[ $c == drum* ]] && kind=drum
  for rep in $(seq "$REPEAT"); do
    a=$(OMP_NUM_THREADS=1 "$RUBBLE" bench "$kind" "$bed" --threads 1 --steps "$STEPS" | rate)
    b=$(OMP_NUM_THREADS=1 "$RUBBLE" bench "$kind" "$bed" --threads 1 --steps "$STEPS" --exact-sums | rate)
    d=$(OMP_NUM_THREADS=2 "$RUBBLE" bench "$kind" "$bed" --threads 2 --steps "$STEPS" | rate)
    m=$(OMP_NUM_THREADS=1 mpirun --oversubscribe -np 2 --bind-to core "$RUBBLE" bench "$kind" "$bed" --threads 1 --steps "$STEPS" | rate)
    l=$(bash "$SHARED/bench/liggghts/run.sh" "$kind" "$bed" 2 "$STEPS" | rate)
    printf '%-10s %-4s %12s %12s %12s %12s %12s\n' "$c" "$rep" "$a" "$b" "$d" "$m" "$l"
  done
done
