#!/usr/bin/env python3
"""Tables for docs/results.md from the studies `make study` writes.

Usage: study_results.py OUT   (OUT/<scene>/summary.csv, as examples/study.sh makes them)

Prints Markdown: importance against weighted at equal N and equal time, the
convergence slopes per point set, the signed filters, the T-buffer, the
accumulation formats, and the setting to pick per filter and error target
across the scenes. Needs numpy (Debian: python3-numpy).
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_study import read_summary, slope, fmt  # noqa: E402

SCENES = ("picket_fence", "star", "wagon_wheel")
TARGETS = (1e-2, 1e-3, 1e-4)


def short(spec):
    return {"gaussian:sigma=0.5,radius=1.5": "gaussian",
            "mitchell:b=0.3333333333333333,c=0.3333333333333333,radius=2": "mitchell",
            "catmull-rom:radius=2": "catmull-rom", "triangle:radius=1": "triangle",
            "box:width=1": "box", "lanczos:a=2,radius=2": "lanczos"}.get(spec, spec)


def gmean(xs):
    xs = [x for x in xs if x > 0 and math.isfinite(x)]
    return math.exp(sum(math.log(x) for x in xs) / len(xs)) if xs else float("nan")


def index(rows):
    return {(r["filter"], r["weighting"], r["points"], r["samples"], r["hardware"], r["accum"]): r
            for r in rows}


def main():
    out = sys.argv[1]
    data = {}
    for s in SCENES:
        p = os.path.join(out, s, "summary.csv")
        if os.path.exists(p):
            data[s] = read_summary(p)
    scenes = list(data)
    idx = {s: index(data[s]) for s in scenes}
    filters = list(dict.fromkeys(r["filter"] for s in scenes for r in data[s]))
    points = ["grid", "jitter", "random", "sobol"]
    ns = sorted(set(r["samples"] for s in scenes for r in data[s] if r["hardware"] == "accum"))
    w = sys.stdout.write

    def rm(s, f, wt, p, n, hw="accum", acc="fp32"):
        r = idx[s].get((f, wt, p, n, hw, acc))
        return r["rmse_mean"] if r else float("nan")

    # A. importance / weighted at equal N.
    w("### Importance against weighted, equal N\n\n")
    w("RMSE of importance over RMSE of weighted (below 1: importance is better), at N = 64 per "
      "scene, and the geometric mean over the scenes and N = 16, 64, 256.\n\n")
    w("| filter | points | " + " | ".join("%s N=64" % s for s in scenes) + " | mean N=16–256 |\n")
    w("|---|---|" + "---:|" * (len(scenes) + 1) + "\n")
    for f in filters:
        for p in points:
            cells = [fmt(rm(s, f, "importance", p, 64) / rm(s, f, "weighted", p, 64), 2) for s in scenes]
            allr = [rm(s, f, "importance", p, n) / rm(s, f, "weighted", p, n)
                    for s in scenes for n in (16, 64, 256)]
            w("| %s | %s | %s | %s |\n" % (short(f), p, " | ".join(cells), fmt(gmean(allr), 2)))

    # B. time per pass, importance against weighted.
    ratios = []
    for s in scenes:
        for (f, wt, p, n, hw, acc), r in idx[s].items():
            if wt == "importance" and hw == "accum" and n >= 16:
                o = idx[s].get((f, "weighted", p, n, hw, acc))
                if o and o["seconds"] > 0:
                    ratios.append(r["seconds"] / o["seconds"])
    if ratios:
        w("\nTime: over the %d pairs at N ≥ 16, importance's seconds per frame over weighted's have "
          "median %s (quartiles %s–%s): a pass costs the same either way, so equal time is equal "
          "N.\n" % (len(ratios), fmt(float(np.median(ratios)), 3),
                     fmt(float(np.percentile(ratios, 25)), 3), fmt(float(np.percentile(ratios, 75)), 3)))

    # C. slopes per point set.
    w("\n### Convergence slopes\n\n")
    w("Fitted slope of log RMSE against log N (N = 4 … 256), median over the six filters.\n\n")
    w("| weighting | points | " + " | ".join(scenes) + " |\n|---|---|" + "---:|" * len(scenes) + "\n")
    for wt in ("weighted", "importance"):
        for p in points:
            cells = []
            for s in scenes:
                sl = []
                for f in filters:
                    pts = [(n, rm(s, f, wt, p, n)) for n in ns]
                    pts = [(n, e) for n, e in pts if math.isfinite(e)]
                    if len(pts) > 2:
                        sl.append(slope([a for a, _ in pts], [b for _, b in pts]))
                cells.append(fmt(float(np.median(sl)), 2) if sl else "–")
            w("| %s | %s | %s |\n" % (wt, p, " | ".join(cells)))
    w("\nPer filter (weighted | importance), the wagon wheel:\n\n| filter | " +
      " | ".join(points) + " |\n|---|" + "---|" * len(points) + "\n")
    s = "wagon_wheel" if "wagon_wheel" in scenes else scenes[-1]
    for f in filters:
        cells = []
        for p in points:
            pair = []
            for wt in ("weighted", "importance"):
                pts = [(n, rm(s, f, wt, p, n)) for n in ns if math.isfinite(rm(s, f, wt, p, n))]
                pair.append(fmt(slope([a for a, _ in pts], [b for _, b in pts]), 2) if len(pts) > 2 else "–")
            cells.append(" / ".join(pair))
        w("| %s | %s |\n" % (short(f), " | ".join(cells)))

    # D. bias and spread at N = 64.
    w("\n### Bias and spread at N = 64 (wagon wheel)\n\n| filter | " +
      " | ".join("%s %s" % (wt[:3], p) for wt in ("weighted", "importance") for p in points) +
      " |\n|---|" + "---|" * 8 + "\n")
    for f in filters:
        cells = []
        for wt in ("weighted", "importance"):
            for p in points:
                r = idx[s].get((f, wt, p, 64, "accum", "fp32"))
                cells.append("%s / %s" % (fmt(r["bias"], 2), fmt(r["spread"], 2)) if r else "–")
        w("| %s | %s |\n" % (short(f), " | ".join(cells)))

    # E. T-buffer.
    w("\n### T-buffer\n\n")
    w("RMSE of the T-buffer rows (N = M, importance weights 1/M) with the best point set per "
      "scene, beside the accumulation buffer's weighted grid at N = 256.\n\n")
    w("| filter | M | " + " | ".join(scenes) + " |\n|---|---|" + "---|" * len(scenes) + "\n")
    for f in filters:
        for m in (2, 4, 8):
            cells = []
            for sc in scenes:
                best = None
                for p in points:
                    e = rm(sc, f, "importance", p, m, "tbuffer:%d" % m)
                    if math.isfinite(e) and (best is None or e < best[0]):
                        best = (e, p)
                cells.append("%s (%s)" % (fmt(best[0], 2), best[1]) if best else "–")
            if any(c != "–" for c in cells):
                w("| %s | %d | %s |\n" % (short(f), m, " | ".join(cells)))
        if all(not math.isfinite(rm(sc, f, "importance", "grid", 2, "tbuffer:2")) for sc in scenes):
            w("| %s | – | no rows: negative lobes |\n" % short(f))
    w("| (accum, weighted grid, N=256) | | " + " | ".join(
        ", ".join("%s %s" % (short(f), fmt(rm(sc, f, "weighted", "grid", 256), 2)) for f in filters[:4])
        for sc in scenes) + " |\n")

    # F. per filter and target: the fastest setting whose worst RMSE over the
    # scenes meets the target, time summed over the scenes.
    w("\n### The setting to pick\n\n")
    w("For each filter, the fastest setting (accumulation buffer, fp32) whose RMSE meets the "
      "target on every scene (worst over the %d scenes), with its time summed over one frame of "
      "each. Where no N ≤ %d does, the N that the best schedule's fitted slope predicts.\n\n"
      % (len(scenes), ns[-1]))
    w("| filter | " + " | ".join("RMSE ≤ %g" % t for t in TARGETS) + " |\n|---|" + "---|" * 3 + "\n")
    for f in filters:
        cand = {}
        for sc in scenes:
            for (ff, wt, p, n, hw, acc), r in idx[sc].items():
                if ff == f and hw == "accum" and acc == "fp32":
                    c = cand.setdefault((wt, p, n), [0.0, 0.0, 0])
                    c[0] = max(c[0], r["rmse_mean"])
                    c[1] += r["seconds"]
                    c[2] += 1
        cand = {k: v for k, v in cand.items() if v[2] == len(scenes)}
        cells = []
        for t in TARGETS:
            ok = sorted(((v[1], k, v[0]) for k, v in cand.items() if v[0] <= t))
            if ok:
                sec, (wt, p, n), e = ok[0]
                cells.append("%s %s N=%d (worst %s, %s s)" % (wt, p, n, fmt(e, 2), fmt(sec, 2)))
            else:
                # Extrapolate the schedule with the smallest worst error at the largest N.
                best = None
                for wt in ("weighted", "importance"):
                    for p in points:
                        pts = [(n, cand[(wt, p, n)][0]) for n in ns if (wt, p, n) in cand]
                        if len(pts) > 2:
                            sl = slope([a for a, _ in pts], [b for _, b in pts])
                            if sl < 0 and (best is None or pts[-1][1] < best[2]):
                                best = (wt, p, pts[-1][1], pts[-1][0], sl)
                if best:
                    wt, p, e, n, sl = best
                    need = n * (e / t) ** (1.0 / -sl)
                    cells.append("none ≤ %d; %s %s needs N ≈ %s (slope %s)"
                                 % (ns[-1], wt, p, fmt(need, 2), fmt(sl, 2)))
                else:
                    cells.append("–")
        w("| %s | %s |\n" % (short(f), " | ".join(cells)))

    # G. formats, from the extra study of examples/study.sh (OUT/formats).
    p = os.path.join(out, "formats", "summary.csv")
    if os.path.exists(p):
        rows = read_summary(p)
        fidx = index(rows)
        fmts = list(dict.fromkeys(r["accum"] for r in rows))
        ffil = list(dict.fromkeys(r["filter"] for r in rows))
        fns = sorted(set(r["samples"] for r in rows))
        fpts = list(dict.fromkeys(r["points"] for r in rows))
        w("\n### Accumulation formats (wagon wheel)\n\n")
        w("RMSE per format and N (%s points); the smallest per row in bold.\n\n" % "/".join(fpts))
        w("| filter | weighting | points | format | " + " | ".join("N=%d" % n for n in fns) + " |\n")
        w("|---|---|---|---|" + "---:|" * len(fns) + "\n")
        for f in ffil:
            for wt in ("weighted", "importance"):
                for pt in fpts:
                    for fm in fmts:
                        es = [fidx.get((f, wt, pt, n, "accum", fm)) for n in fns]
                        vals = [e["rmse_mean"] if e else float("nan") for e in es]
                        if all(math.isnan(v) for v in vals):
                            continue
                        mn = np.nanmin(vals)
                        cells = [("**%s**" % fmt(v, 2)) if v == mn else fmt(v, 2) for v in vals]
                        w("| %s | %s | %s | %s | %s |\n" % (short(f), wt, pt, fm, " | ".join(cells)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
