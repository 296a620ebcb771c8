#!/usr/bin/env bash
# rubble against LIGGGHTS 3.8 on the same beds, the same steps and the same cores, each
# case run by rubble and then at once by LIGGGHTS, so both see the same machine state; with
# REPEAT > 1 the two alternate (rubble, LIGGGHTS, rubble, ...), so that a slow minute of a noisy
# machine falls on both, and the table gives the best of each and the median of the pairs' ratios.
#   bash bench/vs_liggghts.sh                    # beds 10k/50k/200k, poly30, rolling, drum; 2000 steps
#   STEPS=200 bash bench/vs_liggghts.sh          # quick check (poly30: STEPS/2)
#   CASES=drum bash bench/vs_liggghts.sh         # the rotating drum alone (drum_20k in drum.stl)
# Variables: SHARED (default <repo>/../shared), RUBBLE (build/bin/rubble), STEPS (2000),
#   POLY_STEPS (STEPS/2), WARMUP (10, rubble beds; bed.lig has its own 10; the drum has none on
#   either side), CORES ("1 2": rubble threads = LIGGGHTS MPI ranks), CASES ("beds poly30
#   rolling drum"; also poly10), BED_SIZES (the beds of "beds": "10k 50k 200k"), REPEAT (1),
#   OUTDIR (build/bench).
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"

STEPS=${STEPS:-2000}
POLY_STEPS=${POLY_STEPS:-$((STEPS / 2))}
WARMUP=${WARMUP:-10}
CORES=${CORES:-1 2}
CASES=${CASES:-beds poly30 rolling drum}
BED_SIZES=${BED_SIZES:-10k 50k 200k}
[ "$POLY_STEPS" -ge 1 ] || POLY_STEPS=1
has() { [[ " $CASES " == *" $1 "* ]]; }

need_rubble
need_file "$SHARED/bench/liggghts/run.sh"

# LIGGGHTS from Debian, with Open MPI for the runs on more than one rank
if ! command -v liggghts > /dev/null || ! command -v mpirun > /dev/null; then
  echo "+ apt-get install -y liggghts openmpi-bin" >&2
  apt-get install -y liggghts openmpi-bin >&2 || {
    echo "+ apt-get update && apt-get install -y liggghts openmpi-bin" >&2
    apt-get update >&2 && apt-get install -y liggghts openmpi-bin >&2
  }
fi
# run.sh calls python3 for xyz2data.py (standard library only); fall back to Debian's python3
if ! python3 -c 'import gzip, re, sys' > /dev/null 2>&1; then
  echo "bench: python3 on PATH does not work; using /usr/bin first" >&2
  export PATH=/usr/bin:$PATH
fi
echo "# rubble $(git rev-parse --short HEAD 2>/dev/null || echo '?') vs $(dpkg-query -W -f '${Package} ${Version}' liggghts 2>/dev/null || echo liggghts)," \
     "STEPS=$STEPS POLY_STEPS=$POLY_STEPS CORES='$CORES' REPEAT=$REPEAT, $(nproc) cores, python3 = $(command -v python3)" >&2

ROWS=()
both() { # label file cores steps rolling [case bed|drum]
  local label=$1 file=$2 c=$3 steps=$4 rm=$5 kind=${6:-bed} name
  need_file "$file"
  name=$(basename "$file" .xyz.gz)_$rm.c$c
  # the repeats alternate: one rubble run, one LIGGGHTS run, REPEAT times
  local rep rbest=0 lbest=0 rline lline ratios=()
  for ((rep = 1; rep <= REPEAT; rep++)); do
    REPEAT=1 run_rubble "rubble.$name.r$rep" "$file" "$c" "$steps" "$rm" "$kind"
    REPEAT=1 run_liggghts "liggghts.$name.r$rep" "$file" "$c" "$steps" "$rm" "$kind"
    echo "  $R_LINE" >&2
    echo "  $L_LINE" >&2
    [ "$R_N" = "$L_N" ] || echo "bench: rubble has $R_N particles, LIGGGHTS $L_N" >&2
    ratios+=("$(calc "$R_PS / $L_PS")")
    if awk -v a="$R_PS" -v b="$rbest" 'BEGIN { exit !(a > b) }'; then rbest=$R_PS; rline=$R_LINE; fi
    if awk -v a="$L_PS" -v b="$lbest" 'BEGIN { exit !(a > b) }'; then lbest=$L_PS; lline=$L_LINE; fi
  done
  R_PS=$rbest L_PS=$lbest R_LINE=$rline L_LINE=$lline
  local paired
  paired=$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END { printf "%.3g", NR % 2 ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
  ROWS+=("$(printf '| %-22s | %7s | %5s | %9s | %9s | %6s | %6s | %9s | %9s |' "$label" "$R_N" "$c" \
    "$(sci "$R_PS")" "$(sci "$L_PS")" "$(calc "$R_PS / $L_PS")" "$paired" "$(calc "$R_PS / $c")" "$(calc "$L_PS / $c")")")
  echo "  -> $label cores=$c rubble $(sci "$R_PS") LIGGGHTS $(sci "$L_PS") PS/s; pairs' ratios ${ratios[*]}" >&2
}

for c in $CORES; do
  if has beds; then
    for b in $BED_SIZES; do both "bed_$b" "$BEDS/bed_$b.xyz.gz" "$c" "$STEPS" off; done
  fi
  if has poly30; then both "poly30_50k" "$BEDS/poly30_50k.xyz.gz" "$c" "$POLY_STEPS" off; fi
  if has poly10; then both "poly10_50k" "$BEDS/poly10_50k.xyz.gz" "$c" "$POLY_STEPS" off; fi
  if has rolling; then
    for rm in cdt epsd2; do both "bed_50k rolling $rm" "$BEDS/bed_50k.xyz.gz" "$c" "$STEPS" "$rm"; done
  fi
  if has drum; then
    need_file "$SHARED/bench/liggghts/drum.stl"
    both "drum_20k (30 rpm)" "$BEDS/drum_20k.xyz.gz" "$c" "$STEPS" off drum
  fi
done

{
  echo
  echo "rubble vs LIGGGHTS, $(nproc) cores, STEPS=$STEPS (poly $POLY_STEPS), best of $REPEAT; cores = rubble threads = LIGGGHTS MPI ranks"
  echo "PS/s = N x timed steps / wall time of the timed loop (LIGGGHTS: the second 'Loop time')"
  echo
  printf '| %-22s | %7s | %5s | %9s | %9s | %6s | %6s | %9s | %9s |\n' case N cores "rubble" "LIGGGHTS" "ratio" \
    "paired" "rubble/c" "LIGGG./c"
  echo "| ---------------------- | ------- | ----- | --------- | --------- | ------ | ------ | --------- | --------- |"
  printf '%s\n' "${ROWS[@]}"
  echo
  echo "rubble, LIGGGHTS: PS/s, best of $REPEAT; ratio = of the bests; paired = median of the $REPEAT runs' ratios, each"
  echo "rubble run against the LIGGGHTS run right after it; /c = PS/s per core"
} | tee "$OUTDIR/vs_liggghts.txt"
echo "(table also in $OUTDIR/vs_liggghts.txt, logs in $LOGDIR)" >&2
