#!/usr/bin/env bash
# The cost of each rolling-friction model over none, measured in pairs: each round runs the bed
# without rolling and then with every model, back to back, so that a machine whose speed drifts
# over minutes (docs/benchmarks.md) shifts a round's runs together and not its ratio (every
# second round runs them in the reverse order). For
# each model and thread count the script prints the median over the rounds of
# PS/s(off) / PS/s(model) - 1, the same cost from the best run of each, and the spread of the
# rounds. It measures issue 11's "epsd2 costs at most 15 % over none".
#   bash bench/rolling_cost.sh                        # bed_50k, epsd2, 10 rounds of 400 steps, threads 1 and 2
#   ROUNDS=3 STEPS=50 bash bench/rolling_cost.sh      # quick check
#   MODELS="cdt_edem epsd2" BED=bed_10k STEPS=1500 THREADS=1 bash bench/rolling_cost.sh
# Variables: SHARED (default <repo>/../shared), RUBBLE (build/bin/rubble), BED (bed_50k: a file
#   of shared/bench/beds without .xyz.gz), STEPS (400), ROUNDS (10), WARMUP (10), THREADS ("1 2"),
#   MODELS ("epsd2"), OUTDIR (build/bench).
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"

BED=${BED:-bed_50k}
STEPS=${STEPS:-400}
ROUNDS=${ROUNDS:-10}
THREADS=${THREADS:-1 2}
MODELS=${MODELS:-epsd2}
REPEAT=1 # one run a model a round; the rounds are the repeats

need_rubble
file=$BEDS/$BED.xyz.gz
need_file "$file"
table=$LOGDIR/rolling_cost.$BED.txt
: > "$table"
for t in $THREADS; do
  for ((k = 1; k <= ROUNDS; k++)); do
    order="off $MODELS"
    # every second round the other way round, so that a drift within a round cancels out
    ((k % 2)) || order=$(tr ' ' '\n' <<< "$order" | tac | tr '\n' ' ')
    for m in $order; do
      run_rubble "rolling_cost.$BED.$m.t$t.r$k" "$file" "$t" "$STEPS" "$m"
      echo "$t $k $m $R_PS" >> "$table"
    done
  done
done

echo
echo "rolling cost over none on $BED, $STEPS steps a run, $ROUNDS rounds ($(lscpu | sed -n 's/^Model name: *//p' | head -1))"
"$PYTHON" - "$table" <<'PY'
import collections, statistics, sys
runs = collections.defaultdict(dict)  # (threads, round) -> model -> PS/s
for line in open(sys.argv[1]):
    t, k, m, ps = line.split()
    runs[(int(t), int(k))][m] = float(ps)
print("| threads | model | cost, median of rounds | cost from the bests | rounds: min - max |")
print("| --- | --- | --- | --- | --- |")
for t in sorted({t for t, _ in runs}):
    rounds = [r for (tt, _), r in sorted(runs.items()) if tt == t]
    for m in sorted(m for m in rounds[0] if m != "off"):
        costs = [r["off"] / r[m] - 1 for r in rounds]
        best = max(r["off"] for r in rounds) / max(r[m] for r in rounds) - 1
        print(f"| {t} | {m} | {100 * statistics.median(costs):.1f} % | {100 * best:.1f} % "
              f"| {100 * min(costs):.1f} - {100 * max(costs):.1f} % |")
PY
echo "(PS/s of every run: $table)"
