#!/usr/bin/env bash
# Issue 11, item 5: one bed at 1 and 2 threads, the thread counts alternated REPEAT times,
# with each run's rate, peak RSS (/usr/bin/time -v) and time per phase (`rubble bench`).
#   bash bench/scaling.sh BED.xyz.gz [BED2.xyz.gz ...]      # e.g. a 1M bed from bench/make_bed.sh
#   REPEAT=3 STEPS=200 bash bench/scaling.sh "$SHARED/bench/beds/bed_10k.xyz.gz" build/bench/bed_1m.xyz.gz
# Prints, per run:
#   scaling FILE threads=T PS/s=... ns_per_PS=... peak_rss_B_per_particle=...
#   # phases per step: drift ...; lists ...; forces+kick ... [pairs ..., walls ... alone]; after ...; ...
# Variables: RUBBLE (build/bin/rubble), THREADS ("1 2"), REPEAT (2), STEPS (200), OUTDIR (build/bench).
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"
[ $# -ge 1 ] || { echo "usage: bash bench/scaling.sh BED.xyz.gz [...]" >&2; exit 2; }
THREADS=${THREADS:-"1 2"}
REPEAT=${REPEAT:-2}
STEPS=${STEPS:-200}
need_rubble
[ -x /usr/bin/time ] || { echo "bench: /usr/bin/time not found (apt-get install time)" >&2; exit 1; }
echo "# scaling: $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(nproc) cores," \
     "$(lscpu | sed -n 's/^Model name: *//p' | head -1), STEPS=$STEPS" >&2
for f in "$@"; do
  need_file "$f"
  for r in $(seq "$REPEAT"); do
    for t in $THREADS; do
      log=$LOGDIR/scaling.$(basename "$f" .xyz.gz).t$t.r$r.log
      /usr/bin/time -v "$RUBBLE" bench bed "$f" --threads "$t" --steps "$STEPS" > "$log" 2>&1 ||
        { echo "bench: run failed (log $log)" >&2; tail -20 "$log" >&2; exit 1; }
      "$PYTHON" - "$log" "$f" "$t" <<'EOF'
import re, sys
log, f, t = sys.argv[1], sys.argv[2], sys.argv[3]
text = open(log).read()
n = int(re.search(r"N=(\d+)", text).group(1))
ps = float(re.search(r"PS/s=([0-9.e+-]+)", text).group(1))
rss_kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1))
print(f"scaling {f} threads={t} PS/s={ps:.4g} ns_per_PS={1e9 / ps:.1f} peak_rss_B_per_particle={rss_kb * 1024 / n:.0f}")
print(re.search(r"^# phases per step: .*$", text, re.M).group(0))
EOF
    done
  done
done
