#!/usr/bin/env bash
# Writes compression-bed.xyz, the settled fill that compression-bed.yaml compresses: the fill of
# compression.yaml (Table 4's dolomite, seed 1) at 0.9 s, when the piston would start, struck
# level with the rim as a laboratory strikes it (the particles whose centre is inside the
# cylinder and whose top is below the rim), at rest (slower than 0.05 m/s).
#   bash studies/calibration/make-compression-bed.sh [build/bin/rubble]
set -euo pipefail
cd "$(dirname "$0")"
exe=${1:-../../build/bin/rubble}
out=$(mktemp -d)
"$exe" run compression.yaml --set "time.end=0.9 s" --set output.final_particles=true --out "$out" --threads 1 --quiet
{
  echo "# the settled fill of compression.yaml at 0.9 s (make-compression-bed.sh): id x y z radius material"
  awk 'NR > 1 && sqrt($2 * $2 + $3 * $3) <= 0.075 && $4 + $5 <= 0.150 && sqrt($7 * $7 + $8 * $8 + $9 * $9) < 0.05 {
         print $1, $2, $3, $4, $5, $6 }' "$out/final.xyz"
} > compression-bed.xyz
echo "compression-bed.xyz: $(($(wc -l < compression-bed.xyz) - 1)) particles"
rm -rf "$out"
