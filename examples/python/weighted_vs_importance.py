"""Weighted against importance-sampled accumulation: error against passes, from accumcl.study.

Weighted schedules put the passes on a grid and weight them by h(t); importance schedules
draw the times from |h| and weight them equally (what a T-buffer can do). The study measures
each against the exact integral. Usage:
    python weighted_vs_importance.py [OUT.png] [--quick]
"""
import pathlib
import sys

import matplotlib.pyplot as plt
import numpy as np

import accumcl

out = next((a for a in sys.argv[1:] if a.endswith(".png")), "weighted_vs_importance.png")
quick = "--quick" in sys.argv
scene = str(pathlib.Path(__file__).resolve().parents[1] / "picket_fence.json")
samples = [1, 2, 4] if quick else [1, 2, 4, 8, 16, 32, 64, 128]
rows = accumcl.study(scene, frames=1, filters=["gaussian", "catmull-rom"], weightings=["weighted", "importance"],
                     points=["grid", "jitter"], samples=samples, hardware="accum", seeds=1 if quick else 3,
                     repeats=1)
for spec in sorted({r["filter"] for r in rows}):
    for weighting in ["weighted", "importance"]:
        for points, style in [("grid", "-o"), ("jitter", "--s")]:
            sel = [r for r in rows if (r["filter"], r["weighting"], r["points"]) == (spec, weighting, points)]
            n = sorted({r["samples"] for r in sel})
            rmse = [np.mean([r["rmse"] for r in sel if r["samples"] == k]) for k in n]
            plt.loglog(n, rmse, style, label=f"{spec.split(':')[0]}, {weighting}, {points}")
plt.xlabel("passes per frame N")
plt.ylabel("RMSE against the exact integral")
plt.legend(fontsize=7)
plt.savefig(out, dpi=120)
print("wrote", out, f"({len(rows)} runs)")
