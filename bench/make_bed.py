#!/usr/bin/env python3
"""A loose lattice of N spheres of d = 2 mm in an open box, for bench/make_bed.sh to settle.

The box is as the shared beds' (shared/bench/README.md): side 0.048 m * sqrt(N / 10,000), so
the settled bed is about 17 diameters deep whatever N is, and 64 mm high (more when the loose
column needs it). Spheres sit on a cubic lattice of spacing 1.1 d with a jitter of +-0.05 d
(deterministic: random.Random(seed)), so they fall a little and collapse into a random packing.
    /usr/bin/python3 bench/make_bed.py N OUT.xyz.gz [seed]
"""
import gzip
import math
import random
import sys


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    n = int(sys.argv[1])
    out = sys.argv[2]
    seed = int(sys.argv[3]) if len(sys.argv) > 3 else 1
    if n < 1:
        sys.exit("make_bed.py: N must be >= 1")
    d = 2e-3
    r = d / 2
    side = 0.048 * math.sqrt(n / 10000.0)
    a = 1.1 * d
    per_row = max(1, int((side - d) / a) + 1)
    per_layer = per_row * per_row
    layers = (n + per_layer - 1) // per_layer
    top = r + 0.05 * d + (layers - 1) * a + r
    height = max(0.064, top + d)
    rng = random.Random(seed)
    with gzip.open(out, "wt") as f:
        f.write(f"# id x y z radius (SI, metres); box 0 {side:.6g} 0 {side:.6g} 0 {height:.6g}; "
                f"walls at x,y lo/hi and z lo; a loose lattice from bench/make_bed.py (seed {seed})\n")
        k = 0
        for layer in range(layers):
            for i in range(per_row):
                for j in range(per_row):
                    if k == n:
                        break
                    jit = [rng.uniform(-0.05, 0.05) * d for _ in range(3)]
                    x = min(max(r + i * a + jit[0], r), side - r)
                    y = min(max(r + j * a + jit[1], r), side - r)
                    z = r + 0.05 * d + layer * a + jit[2]
                    k += 1
                    f.write(f"{k} {x:.9f} {y:.9f} {z:.9f} {r:.9g}\n")


if __name__ == "__main__":
    main()
