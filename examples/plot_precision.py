#!/usr/bin/python3
"""Plot accumulation error against the number of subframes, per format.

Usage: /usr/bin/python3 plot_precision.py PRECISION.csv OUT.png

PRECISION.csv is what tests/test_precision writes to
BUILD/tests/tmp/precision.csv: header `format,n,colour,max_abs_error,bound`,
one row per (format, N, constant|random colour) with the largest absolute
error over the image against the exact sum and the bound derived in
docs/precision.md. Errors of exactly 0 are drawn at 1e-17.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = []
    with open(sys.argv[1], newline="") as f:
        reader = csv.DictReader(f)
        if reader.fieldnames != ["format", "n", "colour", "max_abs_error", "bound"]:
            sys.exit(f"plot_precision.py: {sys.argv[1]}: unexpected header {reader.fieldnames}")
        rows = list(reader)
    formats = []
    for r in rows:
        if r["format"] not in formats:
            formats.append(r["format"])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for ax, colour in zip(axes, ["constant", "random"]):
        for i, fmt in enumerate(formats):
            sel = [r for r in rows if r["format"] == fmt and r["colour"] == colour]
            n = [int(r["n"]) for r in sel]
            err = [max(float(r["max_abs_error"]), 1e-17) for r in sel]
            bound = [float(r["bound"]) for r in sel]
            line, = ax.loglog(n, err, "o-", label=fmt, color=f"C{i}")
            ax.loglog(n, bound, "--", color=line.get_color(), alpha=0.5)
        ax.axhline(2.0 ** -24, color="grey", lw=0.8, ls=":")
        ax.text(110, 2.0 ** -24 * 1.5, "ulp(0.5..1) of fp32", color="grey", fontsize=8)
        ax.set_title(f"{colour} colour: N x ACCUM 1/N")
        ax.set_xlabel("N (subframes)")
        ax.grid(True, which="major", alpha=0.3)
    axes[0].set_ylabel("max |error| vs exact sum (solid); derived bound (dashed)")
    axes[0].legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
