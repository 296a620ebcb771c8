#!/usr/bin/env bash
# MPI bitwise test: the same case on 1 and on R ranks gives the same final state to the last
# bit (issue 13). Usage: bitwise_ranks.sh RUBBLE MPIEXEC "MPIEXEC_FLAGS" CASE R [R ...]
#   CASE bed:  2400 spheres of two sizes (two grid levels) dropped from a loose lattice into the
#              bench box: falling, piling, list builds, migration between ranks, a rebalance;
#   CASE drum: the same spheres in a closed cylinder turning at 30 rpm about y (a moving mesh:
#              its torque is a sum over ranks), rolling friction epsd2 (histories that migrate).
# The reference is one process without MPI and --exact-sums; each R must give the same bytes.
set -euo pipefail
rubble=$1 mpiexec=$2 flags=$3 case=$4
shift 4
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
"$py" - "$work" "$case" <<'PY'
import math, sys, random
work, case = sys.argv[1], sys.argv[2]
rng = random.Random(13)
lines = []
if case == "bed":
    # a jittered lattice about as tight as the large spheres: some start overlapping
    side, gap = 0.03, 2.0e-3
    header = f"# id x y z radius (SI, metres); box 0 {side} 0 {side} 0 0.08; test bed of two sizes"
    n = 0
    for iz in range(16):
        for iy in range(14):
            for ix in range(14):
                if n >= 2400: break
                r = (0.95e-3 if rng.random() < 0.4 else 0.45e-3) * (1 + 0.05 * rng.random())
                j = [0.2e-3 * (rng.random() - 0.5) for _ in range(3)]
                n += 1
                lines.append(f"{n} {(ix + 0.75) * gap + j[0]:.9f} {(iy + 0.75) * gap + j[1]:.9f} "
                             f"{(iz + 0.75) * gap + j[2]:.9f} {r:.9f}")
else:
    # a closed drum: radius 25 mm, length 24 mm along y, 48 sides; spheres inside it
    R, L, m = 0.025, 0.024, 48
    tri = []
    ring = [(R * math.cos(2 * math.pi * k / m), R * math.sin(2 * math.pi * k / m)) for k in range(m)]
    for k in range(m):
        (x0, z0), (x1, z1) = ring[k], ring[(k + 1) % m]
        tri += [((x0, 0, z0), (x1, 0, z1), (x1, L, z1)), ((x0, 0, z0), (x1, L, z1), (x0, L, z0))]
        tri += [((0, 0, 0), (x1, 0, z1), (x0, 0, z0)), ((0, L, 0), (x0, L, z0), (x1, L, z1))]
    with open(f"{work}/drum.stl", "w") as f:
        f.write("solid drum\n")
        for t in tri:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for v in t: f.write(f"   vertex {v[0]:.9f} {v[1]:.9f} {v[2]:.9f}\n")
            f.write("  endloop\n endfacet\n")
        f.write("endsolid drum\n")
    header = "# id x y z radius (SI, metres); spheres in a drum"
    n, gap = 0, 2.0e-3
    for iz in range(-11, 12):
        for ix in range(-11, 12):
            for iy in range(1, 12):
                x, z, y = ix * gap, iz * gap, iy * gap
                if math.hypot(x, z) > R - 2.5e-3 or n >= 2400: continue
                r = (1.0e-3 if rng.random() < 0.4 else 0.45e-3) * (1 + 0.1 * rng.random())
                j = [0.3e-3 * (rng.random() - 0.5) for _ in range(3)]
                n += 1
                lines.append(f"{n} {x + j[0]:.9f} {y + j[1]:.9f} {z + j[2]:.9f} {r:.9f}")
with open(f"{work}/case.xyz", "w") as f:
    f.write(header + "\n" + "\n".join(lines) + "\n")
PY
args=(bench "$case" "$work/case.xyz" --steps 3000 --dt 1e-5)
[ "$case" = drum ] && args+=(--mesh "$work/drum.stl" --rolling epsd2)
"$rubble" "${args[@]}" --threads 1 --exact-sums --write "$work/ref.txt" >/dev/null
# the reference in id order (the distributed runs write by id; one process in store order)
{ head -1 "$work/ref.txt"; tail -n +2 "$work/ref.txt" | sort -n -k1,1; } > "$work/ref-sorted.txt"
status=0
for r in "$@"; do
  # shellcheck disable=SC2086
  out=$("$mpiexec" -n "$r" $flags "$rubble" "${args[@]}" --threads 1 --write "$work/r$r.txt")
  migrants=$(grep -o '[0-9]* migrants received' <<<"$out" || true)
  if cmp -s <(tail -n +2 "$work/r$r.txt") <(tail -n +2 "$work/ref-sorted.txt"); then
    echo "$case on $r ranks: bitwise identical to one process ($migrants on rank 0)"
  else
    echo "$case on $r ranks: DIFFERS from one process"
    diff <(tail -n +2 "$work/r$r.txt") <(tail -n +2 "$work/ref-sorted.txt") | head -4
    status=1
  fi
done
# hybrid: 2 ranks of 2 OpenMP threads each
# shellcheck disable=SC2086
OMP_NUM_THREADS=2 "$mpiexec" -n 2 $flags "$rubble" "${args[@]}" --threads 2 --write "$work/hybrid.txt" >/dev/null
if cmp -s <(tail -n +2 "$work/hybrid.txt") <(tail -n +2 "$work/ref-sorted.txt"); then
  echo "$case on 2 ranks x 2 threads: bitwise identical to one process"
else
  echo "$case on 2 ranks x 2 threads: DIFFERS from one process"
  status=1
fi
# the comparison must see the order of the sums: with double sums (the order of one process's
# numbering) the final state is not that of exact sums
"$rubble" "${args[@]}" --threads 1 --write "$work/double.txt" >/dev/null
if cmp -s <(tail -n +2 "$work/double.txt" | sort -n -k1,1) <(tail -n +2 "$work/ref-sorted.txt"); then
  echo "$case: double and exact sums gave the same state: the case does not test the order of sums"; status=1
fi
# the states must be those of a run that stirred the particles: particles moved sideways, by
# more than a tenth of the lattice spacing on average
moved=$(paste <(tail -n +2 "$work/ref-sorted.txt") <(tail -n +2 "$work/case.xyz") |
  awk '{d += sqrt(($2 - $7)^2 + ($3 - $8)^2)} END {printf "%.3e", d / NR}')
echo "$case: mean horizontal displacement $moved m"
awk -v d="$moved" 'BEGIN {exit !(d > 2e-4)}' || { echo "the particles hardly moved"; status=1; }
exit $status
