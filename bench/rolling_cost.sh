#!/usr/bin/env bash
# The cost of each rolling-friction model over none: issue 11's "epsd2 costs at most 15 % over
# none". Each measurement is one `rubble bench bed FILE --rolling off --against MODEL`. That
# command runs both models in one process, their timed steps taking turns in blocks of BLOCK
# steps (A B, then B A). A machine whose speed drifts over seconds (docs/benchmarks.md) then
# slows a round's two blocks alike. Each model runs both ways round (off as A, then as B). Each
# block starts with caches the other simulation filled, which costs a refill of the working
# set; in blocks of 20 steps on bed_50k that inflated the cost by several points, so keep
# blocks of 100 steps or more. The script prints, for each model and thread count, the cost
# from both ways round, and rubble's figures for each: the median of the rounds' costs, their
# range, and the cost over the whole runs.
#   bash bench/rolling_cost.sh                        # bed_50k, epsd2, 4000 steps in blocks of 200, threads 1 and 2
#   STEPS=100 BLOCK=20 bash bench/rolling_cost.sh     # quick check
#   MODELS="cdt_edem epsd2" BED=bed_10k STEPS=5000 THREADS=1 bash bench/rolling_cost.sh
# Variables: SHARED (default <repo>/../shared), RUBBLE (build/bin/rubble), BED (bed_50k: a file
#   of shared/bench/beds without .xyz.gz), STEPS (4000), BLOCK (200), WARMUP (10),
#   THREADS ("1 2"), MODELS ("epsd2"), OUTDIR (build/bench).
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"

BED=${BED:-bed_50k}
STEPS=${STEPS:-4000}
BLOCK=${BLOCK:-200}
WARMUP=${WARMUP:-10}
THREADS=${THREADS:-1 2}
MODELS=${MODELS:-epsd2}

need_rubble
file=$BEDS/$BED.xyz.gz
need_file "$file"

# one paired run: A B; leaves the median of the rounds' costs of B over A in P_MEDIAN (a
# fraction), the whole runs' in P_WHOLE, the rounds' range in P_SPREAD and B's PS/s in P_PS_B
paired() {
  local t=$1 a=$2 b=$3 log=$LOGDIR/rolling_cost.$BED.$2-$3.t$1.log line
  show_run "$log" "$RUBBLE" bench bed "$file" --threads "$t" --steps "$STEPS" --warmup "$WARMUP" \
    --block "$BLOCK" --rolling "$a" --against "$b"
  # "# paired: cost of B over A: X % (median of the rounds), Y % (whole runs); rounds L to H %"
  line=$(grep '^# paired: ' "$log")
  P_MEDIAN=$(sed -n 's/.*: \([-0-9.]*\) % (median of the rounds).*/\1/p' <<< "$line")
  P_WHOLE=$(sed -n 's/.*, \([-0-9.]*\) % (whole runs).*/\1/p' <<< "$line")
  P_SPREAD=$(sed -n 's/.*; rounds \(.*\) %$/\1/p' <<< "$line")
  P_PS_B=$(sed -n "s/.* PS\/s=\([^ ]*\) rolling=$b\$/\1/p" "$log")
}

rows=()
for t in $THREADS; do
  for m in $MODELS; do
    # both ways round: the simulation made first may run a little differently from the second
    # (where its memory lies), so the two costs are combined as a geometric mean
    paired "$t" off "$m"; c1=$P_MEDIAN; w1=$P_WHOLE; s1=$P_SPREAD; ps_m=$P_PS_B
    paired "$t" "$m" off; c2=$P_MEDIAN; w2=$P_WHOLE; s2=$P_SPREAD; ps_off=$P_PS_B
    both=$(awk -v a="$c1" -v b="$c2" 'BEGIN { printf "%.1f", 100 * (sqrt((1 + a / 100) / (1 + b / 100)) - 1) }')
    rows+=("| $t | $m | **$both %** | $c1 % ($s1 %) | $c2 % ($s2 %) | $w1 %, $w2 % | $(sci "$ps_off") | $(sci "$ps_m") |")
  done
done

echo
echo "rolling cost over none on $BED: $STEPS timed steps of each model in blocks of $BLOCK ($(lscpu | sed -n 's/^Model name: *//p' | head -1))"
echo "| threads | model | cost | model over off: median (rounds) | off over model: median (rounds) | whole runs | PS/s off | PS/s model |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- |"
printf '%s\n' "${rows[@]}"
echo "cost: the geometric mean of both ways round, sqrt((1 + model over off) / (1 + off over model)) - 1"
echo "(logs: $LOGDIR/rolling_cost.$BED.*.log)"
