#!/usr/bin/python3
"""Draw temporal filters h(t) beside their frequency responses H(f).

Usage: /usr/bin/python3 plot_filters.py CURVES.csv OUT.png

CURVES.csv is what `accumcl filters --csv` writes: header
`filter,curve,x,value`; curve `h` rows sample h(t) (x = t in frames), `H` rows
sample H(f) (x = f in cycles/frame; its real part), `Hi` rows its imaginary
part (only for a filter that is not even, such as a shutter curve: then the
panel shows |H| solid and Re H dotted), a `delta` row marks the comb's unit
impulse at t = x. One row of panels per filter, in the order of the file, like
Figure 1 of Dachille & Kaufman, "High-Degree Temporal Antialiasing".
`accumcl filters --plot OUT.png` runs this script.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_curves(path):
    order, curves = [], {}
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != ["filter", "curve", "x", "value"]:
            sys.exit(f"plot_filters.py: {path}: unexpected header {reader.fieldnames}")
        for row in reader:
            name = row["filter"]
            if name not in curves:
                order.append(name)
                curves[name] = {"h": ([], []), "H": ([], []), "Hi": ([], []), "delta": ([], [])}
            xs, ys = curves[name][row["curve"]]
            xs.append(float(row["x"]))
            ys.append(float(row["value"]))
    return order, curves


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    order, curves = read_curves(sys.argv[1])
    if not order:
        sys.exit("plot_filters.py: no filters in " + sys.argv[1])
    n = len(order)
    tmax = max([max(abs(x) for x in c["h"][0]) for c in curves.values() if c["h"][0]] or [1.0])
    fig, axes = plt.subplots(n, 2, figsize=(9, 1.3 * n + 0.8), squeeze=False,
                             sharex="col", constrained_layout=True)
    for row, name in enumerate(order):
        c = curves[name]
        ax_h, ax_f = axes[row]
        if c["delta"][0]:
            for x, y in zip(*c["delta"]):
                ax_h.annotate("", xy=(x, y), xytext=(x, 0),
                              arrowprops=dict(arrowstyle="-|>", color="C0", lw=1.5))
            ax_h.set_ylim(-0.1, 1.2)
        else:
            # Zero outside the sampled support, out to the common range.
            ts, hs = c["h"]
            ax_h.plot([-tmax] + ts + [tmax], [0.0] + hs + [0.0], color="C0", lw=1.2)
        ax_h.axhline(0.0, color="0.6", lw=0.6)
        ax_h.set_xlim(-tmax, tmax)
        ax_h.text(0.01, 0.93, name, transform=ax_h.transAxes, ha="left", va="top", fontsize=8,
                  bbox=dict(facecolor="white", edgecolor="none", alpha=0.8, pad=1.0))
        if c["Hi"][0]:
            fs, re = c["H"]
            im = c["Hi"][1]
            ax_f.plot(fs, [(a * a + b * b) ** 0.5 for a, b in zip(re, im)], color="C3", lw=1.2)
            ax_f.plot(fs, re, color="C3", lw=0.8, ls="--")
        else:
            ax_f.plot(*c["H"], color="C3", lw=1.2)
        ax_f.axhline(0.0, color="0.6", lw=0.6)
        for level in (0.5, -0.5):
            ax_f.axhline(level, color="0.75", lw=0.6, ls=":")
        ax_f.set_ylim(-0.35, 1.08)
        for ax in (ax_h, ax_f):
            ax.tick_params(labelsize=7)
    axes[0][0].set_title("impulse response h(t)", fontsize=9)
    if any(c["Hi"][0] for c in curves.values()):
        axes[0][1].set_title("H(f): |H| solid, Re H dashed where complex; dotted: |H| = 1/2", fontsize=9)
    else:
        axes[0][1].set_title("frequency response H(f); dotted: |H| = 1/2", fontsize=9)
    axes[-1][0].set_xlabel("t (frames)", fontsize=8)
    axes[-1][1].set_xlabel("f (cycles/frame)", fontsize=8)
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
