#!/usr/bin/env python3
"""Plots and report of an `accumcl study` (docs/study.md).

Usage: plot_study.py DIR [--die-with PID]

Reads DIR/summary.csv (one row per setting) and DIR/skipped.txt, writes
  DIR/error_vs_samples.png  RMSE against N, log-log, one panel per filter and
                            one curve per weighting x points (fitted slope in
                            the legend), accumulation buffer, first format;
  DIR/error_vs_seconds.png  RMSE against seconds per frame, every setting, the
                            Pareto front marked;
  DIR/accum_formats.png     RMSE against N per accumulation format (when the
                            study has more than one);
  DIR/report.md             slopes, weighted against importance, the Pareto
                            settings for error targets 1e-2, 1e-3 and 1e-4,
                            the T-buffer rows, the fence contrast, the formats.
Each file is written under a temporary name beside it and renamed when
complete. With --die-with PID (what `accumcl study` passes: its own pid) the
script ends when that process ends, an interrupted command included, and
leaves no file behind half-written.
Needs numpy and matplotlib (Debian: python3-numpy python3-matplotlib).
"""
import contextlib
import csv
import math
import os
import signal
import sys


def die_with(pid):
    """End (SIGTERM, cleaned up as below) when process `pid`, our parent, ends."""
    signal.signal(signal.SIGTERM, lambda sig, frame: sys.exit(128 + sig))
    try:
        import ctypes
        PR_SET_PDEATHSIG = 1
        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, int(signal.SIGTERM))
    except (OSError, AttributeError):
        pass
    # Gone before the prctl took effect: nothing to draw for.
    if os.getppid() != pid:
        sys.exit(128 + signal.SIGTERM)


if __name__ == "__main__" and len(sys.argv) == 4 and sys.argv[2] == "--die-with":
    die_with(int(sys.argv[3]))

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

TARGETS = (1e-2, 1e-3, 1e-4)
STYLE = {  # (weighting, points) -> matplotlib style
    ("weighted", "grid"): ("C0", "-"), ("weighted", "jitter"): ("C1", "-"),
    ("weighted", "random"): ("C2", "-"), ("weighted", "sobol"): ("C3", "-"),
    ("importance", "grid"): ("C0", "--"), ("importance", "jitter"): ("C1", "--"),
    ("importance", "random"): ("C2", "--"), ("importance", "sobol"): ("C3", "--"),
}


def read_summary(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k in ("rmse_mean", "rmse_min", "rmse_max", "psnr", "max_abs", "bias", "spread",
                      "seconds", "contrast_error"):
                r[k] = float(r[k]) if r[k] not in ("", None) else float("nan")
            for k in ("samples", "seeds", "frames"):
                r[k] = int(r[k])
            rows.append(r)
    return rows


@contextlib.contextmanager
def written(path):
    """Yields a temporary name beside `path` (same extension: savefig picks the
    format by it), renamed to `path` when the block completes, removed when
    it does not (an exception, SIGTERM, Ctrl-C)."""
    d, base = os.path.split(path)
    stem, ext = os.path.splitext(base)
    tmp = os.path.join(d, ".%s.tmp%d%s" % (stem, os.getpid(), ext))
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise


def slope(ns, errs, n_min=4):
    """Least-squares slope of log(err) against log(N) over N >= n_min (all N when fewer
    than two remain); NaN when fewer than two points have a positive error."""
    pts = [(n, e) for n, e in zip(ns, errs) if e > 0 and n >= n_min]
    if len(pts) < 2:
        pts = [(n, e) for n, e in zip(ns, errs) if e > 0]
    if len(pts) < 2:
        return float("nan")
    x = np.log([p[0] for p in pts])
    y = np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def curves(rows, accum):
    """{(filter, weighting, points): [(N, row), ...]} on the accumulation buffer."""
    out = {}
    for r in rows:
        if r["hardware"] == "accum" and r["accum"] == accum:
            out.setdefault((r["filter"], r["weighting"], r["points"]), []).append((r["samples"], r))
    for v in out.values():
        v.sort(key=lambda p: p[0])
    return out


def label(r):
    s = "%s %s %s N=%d" % (r["filter"], r["weighting"], r["points"], r["samples"])
    if r["hardware"] != "accum":
        s += " " + r["hardware"]
    elif r["accum"] != "fp32":
        s += " " + r["accum"]
    return s


def pareto(rows):
    """Settings no other setting beats in both seconds and error, fastest first."""
    front, best = [], float("inf")
    for r in sorted(rows, key=lambda r: (r["seconds"], r["rmse_mean"])):
        if r["rmse_mean"] < best:
            front.append(r)
            best = r["rmse_mean"]
    return front


def fmt(x, digits=3):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return "%.*g" % (digits, x)


def panels(filters, draw, xlabel, title, path):
    """One log-log panel per filter, three to a row: draw(ax, filter) plots
    into each; the panels share their labels, grid and file."""
    cols = min(3, len(filters))
    nrows = (len(filters) + cols - 1) // cols
    fig, axes = plt.subplots(nrows, cols, figsize=(5.2 * cols, 4.0 * nrows), squeeze=False)
    for i, flt in enumerate(filters):
        ax = axes[i // cols][i % cols]
        draw(ax, flt)
        ax.set_title(flt, fontsize=9)
        ax.set_xlabel(xlabel)
        ax.set_ylabel("RMSE against the reference")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6.5)
    for j in range(len(filters), nrows * cols):
        axes[j // cols][j % cols].axis("off")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    with written(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def plot_error_vs_samples(rows, accum, path):
    cs = curves(rows, accum)

    def draw(ax, flt):
        for (f, w, p), pts in cs.items():
            if f != flt:
                continue
            ns = [n for n, _ in pts]
            es = [r["rmse_mean"] for _, r in pts]
            color, ls = STYLE.get((w, p), ("k", ":"))
            ax.loglog(ns, [max(e, 1e-12) for e in es], ls, color=color, marker=".",
                      label="%s %s (slope %s)" % (w, p, fmt(slope(ns, es), 2)))

    panels(list(dict.fromkeys(k[0] for k in cs)), draw, "N (passes per frame)",
           "%s: error against N (%s accumulation; solid weighted, dashed importance)"
           % (rows[0]["scene"], accum), path)


def plot_error_vs_seconds(rows, path):
    """One panel per filter: each setting's error against its time, the filter's
    Pareto front marked (errors are against that filter's own reference, so
    fronts compare settings of one filter only)."""
    colours = {"weighted": "C2", "importance": "C1", "T-buffer": "C0"}

    def draw(ax, flt):
        sel = [r for r in rows if r["filter"] == flt]
        groups = {}
        for r in sel:
            groups.setdefault("T-buffer" if r["hardware"] != "accum" else r["weighting"], []).append(r)
        for key, g in sorted(groups.items()):
            ax.loglog([r["seconds"] for r in g], [max(r["rmse_mean"], 1e-12) for r in g], ".",
                      color=colours[key], alpha=0.6, label=key)
        front = pareto(sel)
        xs = [r["seconds"] for r in front]
        ys = [max(r["rmse_mean"], 1e-12) for r in front]
        ax.loglog(xs, ys, "k-", drawstyle="steps-post", lw=1.0, label="Pareto front")
        ax.loglog(xs, ys, "ko", mfc="none", ms=6)
        for t in TARGETS:
            ax.axhline(t, color="grey", lw=0.6, ls=":")

    panels(list(dict.fromkeys(r["filter"] for r in rows)), draw,
           "seconds per frame (median of the repeats)",
           "%s: error against time, Pareto front per filter" % rows[0]["scene"], path)


def plot_formats(rows, formats, path):
    filters = list(dict.fromkeys(r["filter"] for r in rows))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, weighting in zip(axes, ("weighted", "importance")):
        for i, flt in enumerate(filters):
            for j, fm in enumerate(formats):
                pts = sorted((r["samples"], r["rmse_mean"]) for r in rows
                             if r["filter"] == flt and r["accum"] == fm and r["hardware"] == "accum"
                             and r["weighting"] == weighting and r["points"] == "grid")
                if pts:
                    ax.loglog([p[0] for p in pts], [max(p[1], 1e-12) for p in pts],
                              ["-", "--", ":", "-."][j % 4], color="C%d" % i, marker=".",
                              label="%s %s" % (flt, fm))
        ax.set_title("%s grid" % weighting, fontsize=9)
        ax.set_xlabel("N")
        ax.set_ylabel("RMSE")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    with written(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def report(rows, skipped, formats, out):
    scene = rows[0]["scene"]
    refs = sorted(set(r["reference"] for r in rows))
    w = out.write
    w("# Study of %s\n\n" % scene)
    w("%d settings; reference: %s. RMSE is the mean over frames and seeds; bias and spread "
      "as in docs/study.md (bias² + spread² = mean RMSE² over seeds).\n\n"
      % (len(rows), ", ".join(refs)))
    w("![error against N](error_vs_samples.png)\n\n![error against time](error_vs_seconds.png)\n\n")

    main = formats[0]
    cs = curves(rows, main)
    w("## Convergence slopes (%s accumulation)\n\n" % main)
    w("Least-squares slope of log RMSE against log N over N ≥ 4.\n\n")
    w("| filter | weighting | points | slope | RMSE at smallest N | RMSE at largest N | bias | spread |\n")
    w("|---|---|---|---:|---:|---:|---:|---:|\n")
    for (f, wt, p), pts in cs.items():
        ns = [n for n, _ in pts]
        es = [r["rmse_mean"] for _, r in pts]
        last = pts[-1][1]
        w("| %s | %s | %s | %s | %s (N=%d) | %s (N=%d) | %s | %s |\n"
          % (f, wt, p, fmt(slope(ns, es), 2), fmt(es[0]), ns[0], fmt(es[-1]), ns[-1],
             fmt(last["bias"]), fmt(last["spread"])))

    w("\n## Importance against weighted\n\n")
    w("Ratio of RMSE, importance / weighted, at equal N (below 1: importance is better), and at "
      "equal time: importance's RMSE interpolated (log-log) at the seconds weighted needs for its "
      "largest N, over weighted's RMSE there.\n\n")
    all_n = sorted(set(r["samples"] for r in rows if r["hardware"] == "accum"))
    show_n = [n for n in (4, 16, 64, 256) if n in all_n] or all_n[-3:]
    w("| filter | points | " + " | ".join("N=%d" % n for n in show_n) + " | equal time |\n")
    w("|---|---|" + "---:|" * (len(show_n) + 1) + "\n")
    for (f, wt, p), pts in cs.items():
        if wt != "weighted" or (f, "importance", p) not in cs:
            continue
        wd = {n: r for n, r in pts}
        im = {n: r for n, r in cs[(f, "importance", p)]}
        cells = []
        for n in show_n:
            if n in wd and n in im and wd[n]["rmse_mean"] > 0:
                cells.append(fmt(im[n]["rmse_mean"] / wd[n]["rmse_mean"], 2))
            else:
                cells.append("–")
        last_w = pts[-1][1]
        ts = [r["seconds"] for _, r in cs[(f, "importance", p)]]
        es = [r["rmse_mean"] for _, r in cs[(f, "importance", p)]]
        eq = float("nan")
        if len(ts) > 1 and min(ts) <= last_w["seconds"] <= max(ts) and last_w["rmse_mean"] > 0:
            order = np.argsort(ts)
            lt = np.log(np.array(ts)[order])
            le = np.log(np.maximum(np.array(es)[order], 1e-15))
            eq = math.exp(float(np.interp(math.log(last_w["seconds"]), lt, le))) / last_w["rmse_mean"]
        w("| %s | %s | %s | %s |\n" % (f, p, " | ".join(cells), fmt(eq, 2)))

    w("\n## Pareto-optimal settings\n\n")
    w("Each filter's error is against its own exact image, so the front is per filter: the "
      "fastest setting of that filter whose RMSE (mean over frames and seeds) is at or below "
      "each target. Times are medians on this machine; settings within a few percent of each "
      "other's time are a tie.\n\n")
    w("| filter | " + " | ".join("RMSE ≤ %g" % t for t in TARGETS) + " |\n|---|" +
      "---|" * len(TARGETS) + "\n")
    fronts = {}
    for flt in dict.fromkeys(r["filter"] for r in rows):
        front = pareto([r for r in rows if r["filter"] == flt])
        fronts[flt] = front
        cells = []
        for t in TARGETS:
            ok = [r for r in front if r["rmse_mean"] <= t]
            if ok:
                r = ok[0]
                setting = label(r)[len(flt) + 1:]
                cells.append("%s: %s in %s s" % (setting, fmt(r["rmse_mean"], 2), fmt(r["seconds"], 2)))
            else:
                best = min((r for r in rows if r["filter"] == flt), key=lambda r: r["rmse_mean"])
                cells.append("not reached (best %s)" % fmt(best["rmse_mean"], 2))
        w("| %s | %s |\n" % (flt, " | ".join(cells)))
    w("\nThe fronts, fastest first:\n\n| filter | setting | RMSE | seconds |\n|---|---|---:|---:|\n")
    for flt, front in fronts.items():
        for r in front:
            w("| %s | %s | %s | %s |\n" % (flt, label(r)[len(flt) + 1:], fmt(r["rmse_mean"]),
                                          fmt(r["seconds"])))

    tb = [r for r in rows if r["hardware"] != "accum"]
    w("\n## T-buffer\n\n")
    if tb:
        w("Rows at N = M with importance weights (1/M each), against the accumulation buffer's "
          "RMSE for the same schedule.\n\n")
        w("| filter | hardware | points | RMSE | accumulation buffer RMSE | bias | spread |\n"
          "|---|---|---|---:|---:|---:|---:|\n")
        acc = {(r["filter"], r["weighting"], r["points"], r["samples"]): r for r in rows
               if r["hardware"] == "accum" and r["accum"] == main}
        for r in tb:
            a = acc.get((r["filter"], r["weighting"], r["points"], r["samples"]))
            w("| %s | %s | %s | %s | %s | %s | %s |\n"
              % (r["filter"], r["hardware"], r["points"], fmt(r["rmse_mean"]),
                 fmt(a["rmse_mean"]) if a else "–", fmt(r["bias"]), fmt(r["spread"])))
    else:
        w("No T-buffer rows in this sweep.\n")

    if any(not math.isnan(r["contrast_error"]) for r in rows):
        w("\n## Fence: residual contrast of the fundamental\n\n")
        w("Signed contrast of the fence's fundamental (1 = the still fence, negative = reversed) "
          "minus the reference's, mean over frames and seeds.\n\n")
        w("| filter | weighting | points | " + " | ".join("N=%d" % n for n in show_n) + " |\n")
        w("|---|---|---|" + "---:|" * len(show_n) + "\n")
        for (f, wt, p), pts in cs.items():
            d = {n: r for n, r in pts}
            w("| %s | %s | %s | %s |\n" % (f, wt, p, " | ".join(
                fmt(d[n]["contrast_error"], 2) if n in d else "–" for n in show_n)))

    if len(formats) > 1:
        w("\n## Accumulation formats\n\n![formats](accum_formats.png)\n\n")
        w("The N of the smallest RMSE per format (grid points): beyond it more passes do not help.\n\n")
        w("| filter | weighting | " + " | ".join(formats) + " |\n|---|---|" + "---|" * len(formats) + "\n")
        for f in dict.fromkeys(r["filter"] for r in rows):
            for wt in ("weighted", "importance"):
                cells = []
                for fm in formats:
                    pts = [r for r in rows if r["filter"] == f and r["accum"] == fm and
                           r["weighting"] == wt and r["points"] == "grid" and r["hardware"] == "accum"]
                    if pts:
                        b = min(pts, key=lambda r: r["rmse_mean"])
                        cells.append("N=%d (%s)" % (b["samples"], fmt(b["rmse_mean"])))
                    else:
                        cells.append("–")
                if any(c != "–" for c in cells):
                    w("| %s | %s | %s |\n" % (f, wt, " | ".join(cells)))

    if skipped:
        w("\n## Settings without rows\n\n")
        for s in skipped:
            w("- %s\n" % s)


def main():
    if len(sys.argv) not in (2, 4) or (len(sys.argv) == 4 and sys.argv[2] != "--die-with"):
        sys.stderr.write("usage: plot_study.py DIR [--die-with PID]\n")
        return 2
    d = sys.argv[1]
    summary = os.path.join(d, "summary.csv")
    if not os.path.exists(summary):
        sys.stderr.write("plot_study.py: %s: no such file\n" % summary)
        return 2
    rows = read_summary(summary)
    if not rows:
        sys.stderr.write("plot_study.py: %s has no rows\n" % summary)
        return 2
    skipped = []
    if os.path.exists(os.path.join(d, "skipped.txt")):
        with open(os.path.join(d, "skipped.txt")) as f:
            skipped = [line.strip() for line in f if line.strip()]
    formats = list(dict.fromkeys(r["accum"] for r in rows if r["hardware"] == "accum"))
    if not formats:
        formats = ["fp32"]
    if curves(rows, formats[0]):
        plot_error_vs_samples(rows, formats[0], os.path.join(d, "error_vs_samples.png"))
    plot_error_vs_seconds(rows, os.path.join(d, "error_vs_seconds.png"))
    if len(formats) > 1:
        plot_formats(rows, formats, os.path.join(d, "accum_formats.png"))
    with written(os.path.join(d, "report.md")) as tmp:
        with open(tmp, "w") as out:
            report(rows, skipped, formats, out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
