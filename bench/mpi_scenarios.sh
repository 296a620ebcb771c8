#!/usr/bin/env bash
# Scenario runs (`rubble run`) on one process and on MPI ranks, side by side: the wall time of
# the stepping loop and the particle-steps per second (summary.json), for
#   1x1 double : one process, one thread, double sums (the default)
#   1x1 exact  : one process, one thread, contact.exact_sums: true
#   1x2 double : one process, two threads
#   Rx1 MPI    : mpirun -np R, one thread a rank (exact sums, bitwise the same as 1x1 exact)
# Usage: bash bench/mpi_scenarios.sh [SCENARIO END]...   (default: the hopper to 0.4 s and the
# hammer crusher to 0.36 s); RANKS=2 REPEAT=1.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
rubble=${RUBBLE:-$here/build/bin/rubble}
ranks=${RANKS:-2}
repeat=${REPEAT:-1}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
if [ $# -eq 0 ]; then
  set -- "$here/examples/hopper-discharge.yaml" 0.4 "$here/examples/machines/hammer-crusher.yaml" 0.36
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
report() { # report LABEL DIR
  /usr/bin/python3 - "$1" "$2/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[2]))
print(f"  {sys.argv[1]:<11} wall {s['wall_time_s']:7.2f} s  {s['particle_steps_per_s']:.3g} PS/s  "
      f"{s['particles']} particles at the end, {s['steps']} steps")
PY
}
lscpu | grep -E "Model name|^CPU\(s\)" | sed 's/^/# /'
while [ $# -ge 2 ]; do
  scenario=$1 end=$2
  shift 2
  common=(run "$scenario" --quiet --set "time.end=$end" --set output.vtk=false --set output.plots=false)
  echo "$(basename "$scenario") to $end s:"
  for k in $(seq "$repeat"); do
    "$rubble" "${common[@]}" --threads 1 --fixed-threads --out "$work/d1" && report "1x1 double" "$work/d1"
    "$rubble" "${common[@]}" --threads 1 --fixed-threads --set contact.exact_sums=true --out "$work/e1" &&
      report "1x1 exact" "$work/e1"
    "$rubble" "${common[@]}" --threads 2 --fixed-threads --out "$work/d2" && report "1x2 double" "$work/d2"
    mpirun --oversubscribe -np "$ranks" "$rubble" "${common[@]}" --threads 1 --fixed-threads --out "$work/m" &&
      report "${ranks}x1 MPI" "$work/m"
  done
done
