#!/usr/bin/env bash
# A settled bed of N spheres in the manner of the shared beds (shared/bench/README.md, case
# `bed`: d = 2 mm, the same physics, an open box whose side grows as sqrt(N) so the bed is
# about 17 diameters deep): a loose lattice (bench/make_bed.py) settled under gravity with the
# bed's own contact law by `rubble bench bed ... --write`.
#   bash bench/make_bed.sh N OUT.xyz.gz            # e.g. bash bench/make_bed.sh 1000000 build/bench/bed_1m.xyz.gz
# Variables: RUBBLE (build/bin/rubble), THREADS (all cores), STEPS (settling steps at 1e-5 s;
# 30,000: the lattice falls 0.1 d per layer and the bed comes to rest well within it), SEED (1).
# Cost: N x STEPS particle-steps, about 1 h for 1M particles on 2 cores.
set -euo pipefail
# shellcheck source=bench/lib.sh
source "$(dirname "$0")/lib.sh"
[ $# -eq 2 ] || { echo "usage: bash bench/make_bed.sh N OUT.xyz.gz" >&2; exit 2; }
N=$1
OUT=$2
STEPS=${STEPS:-30000}
THREADS=${THREADS:-$(nproc)}
need_rubble
tmp=$(mktemp --suffix=.xyz.gz)
trap 'rm -f "$tmp"' EXIT
"$PYTHON" bench/make_bed.py "$N" "$tmp" "${SEED:-1}"
"$RUBBLE" bench bed "$tmp" --threads "$THREADS" --steps "$STEPS" --write "${OUT%.gz}"
gzip -f "${OUT%.gz}"
[ "${OUT%.gz}" = "$OUT" ] && mv "$OUT.gz" "$OUT"
echo "bench: settled bed of $N spheres in $OUT" >&2
