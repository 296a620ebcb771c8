#!/usr/bin/python3
"""Plot of a rubble calibration folder: calibration.png.

usage: calibration_plot.py CAL_DIR

Reads CAL_DIR/calibration.json and CAL_DIR/evaluations.csv (written by `rubble calibrate`).
Two parameters: the objective map (every evaluation in the parameter plane, coloured by
log10 objective, the best with its uncertainty bars and the noise region of the fitted
quadratic) beside the convergence (best objective so
far against the evaluation). One parameter: the objective against it, the noise band and the
best with its uncertainty, beside the convergence. More: the convergence alone.
Written as calibration.png.part, then renamed. Runs with Debian's /usr/bin/python3.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(d):
    with open(os.path.join(d, "calibration.json")) as f:
        cal = json.load(f)
    with open(os.path.join(d, "evaluations.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    names = [p["name"] for p in cal["parameters"]]
    obj = [float(r["objective"]) for r in rows]
    best = cal["best"]
    # the noise the uncertainty is for: the targets' own, or the quadratic fit's scatter when larger
    q = cal.get("quadratic", {})
    limit = cal["objective"] + max(cal["noise"], q.get("noise", 0.0) if q.get("ok") else 0.0)
    n = len(names)
    fig, axes = plt.subplots(1, 2 if n <= 2 else 1, figsize=(11 if n <= 2 else 6, 4.5), squeeze=False)
    axes = axes[0]
    conv = axes[-1]
    run_best, seq = math.inf, []
    for v in obj:
        run_best = min(run_best, v)
        seq.append(run_best)
    conv.semilogy(range(len(obj)), [max(v, 1e-16) for v in obj], "o", ms=3, color="0.6", label="evaluation")
    conv.semilogy(range(len(seq)), [max(v, 1e-16) for v in seq], "-", color="C0", label="best so far")
    conv.axhline(max(limit, 1e-16), color="C3", ls=":", label="best + noise")
    conv.set_xlabel("evaluation")
    conv.set_ylabel("objective")
    conv.legend(fontsize=8)
    conv.set_title("convergence")
    if n == 2:
        ax = axes[0]
        x = [float(r[names[0]]) for r in rows]
        y = [float(r[names[1]]) for r in rows]
        sc = ax.scatter(x, y, c=[math.log10(max(v, 1e-16)) for v in obj], cmap="viridis_r", s=30)
        fig.colorbar(sc, ax=ax, label="log10 objective")
        b0, b1 = best[names[0]], best[names[1]]
        ax.errorbar([b0["value"]], [b1["value"]], xerr=[b0["uncertainty"]], yerr=[b1["uncertainty"]], fmt="r*", ms=14,
                    capsize=4, label="best ± uncertainty")
        # the noise region of the fitted quadratic: its projections are the half-widths, its tilt
        # the parameters' correlation
        q = cal.get("quadratic", {})
        if q.get("ok"):
            w0, w1 = q["half_width"][names[0]], q["half_width"][names[1]]
            rho = q["correlation"].get(f"{names[0]},{names[1]}", 0.0)
            ts = [2 * math.pi * k / 120 for k in range(121)]
            ax.plot([b0["value"] + w0 * math.cos(t) for t in ts],
                    [b1["value"] + w1 * (rho * math.cos(t) + math.sqrt(max(0.0, 1 - rho * rho)) * math.sin(t)) for t in ts],
                    "r-", lw=1, label="quadratic: objective < best + noise")
        lo0, hi0 = cal["parameters"][0]["bounds"]
        lo1, hi1 = cal["parameters"][1]["bounds"]
        ax.set_xlim(lo0, hi0)
        ax.set_ylim(lo1, hi1)
        ax.set_xlabel(names[0])
        ax.set_ylabel(names[1])
        ax.legend(fontsize=8)
        ax.set_title("objective map")
    elif n == 1:
        ax = axes[0]
        x = [float(r[names[0]]) for r in rows]
        order = sorted(range(len(x)), key=lambda k: x[k])
        ax.semilogy([x[k] for k in order], [max(obj[k], 1e-16) for k in order], "o-", ms=4)
        ax.axhline(max(limit, 1e-16), color="C3", ls=":", label="best + noise")
        b = best[names[0]]
        ax.axvspan(b["value"] - b["uncertainty"], b["value"] + b["uncertainty"], color="C1", alpha=0.2,
                   label="best ± uncertainty")
        ax.axvline(b["value"], color="C1")
        ax.set_xlabel(names[0])
        ax.set_ylabel("objective")
        ax.legend(fontsize=8)
        ax.set_title("objective")
    fig.suptitle(f"calibration {cal['name']} ({cal['method']}, {cal['evaluations']} evaluations)")
    fig.tight_layout()
    tmp = os.path.join(d, "calibration.png.part")
    fig.savefig(tmp, dpi=110, format="png")
    os.replace(tmp, os.path.join(d, "calibration.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    main(sys.argv[1])
