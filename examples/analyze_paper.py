#!/usr/bin/python3
"""Measurements for docs/paper.md, from the rendered EXR frames themselves.

Usage: analyze_paper.py ACCUMCL_BINARY FRAME_DIR

Reads the frames through `oiiotool --dumpdata` (no Python image library
needed) and prints two Markdown tables:

1. The picket fence (examples/picket_fence.json): the signed residual contrast
   of each frame, i.e. the fence's fundamental (period P) measured along the
   middle row, projected onto the phase of the slats at that frame and divided
   by the same measurement on the still frame 0. +1 is the fence as it
   stands, 0 a uniform grey, a negative value the reversed pattern (posts
   where the gaps are). Beside it: the prediction H_t(s) of the temporal
   filter at s = v/P slats per frame, taken from `accumcl filters --csv`.
2. The wagon wheel (examples/wagon_wheel.json): the apparent rotation per
   frame measured from the phase of the S-th angular harmonic along a circle
   between hub and rim, and that harmonic's amplitude relative to a still
   (comb) frame.
"""
import cmath
import math
import os
import re
import subprocess
import sys

import numpy as np

PIXEL = re.compile(r"\s*Pixel \((\d+), (\d+)\):\s*(.*)")


def read_exr(path):
    """The image as a float array [height, width, channels]."""
    out = subprocess.run(["oiiotool", "--dumpdata:empty=1", path], check=True,
                         capture_output=True, text=True).stdout.splitlines()
    m = re.search(r":\s*(\d+) x\s*(\d+), (\d+) channel", out[0])
    w, h, c = int(m.group(1)), int(m.group(2)), int(m.group(3))
    img = np.zeros((h, w, c))
    for line in out[1:]:
        p = PIXEL.match(line)
        if p:
            img[int(p.group(2)), int(p.group(1)), :] = [float(v) for v in p.group(3).split()[:c]]
    return img


def filter_response(accumcl, spec, f):
    """H(f) of a temporal filter, from `accumcl filters --csv` on a 0.01 grid."""
    csv = subprocess.run([accumcl, "filters", "--filter", spec, "--csv", "-", "--fmax", "10",
                          "--samples", "1001"], check=True, capture_output=True, text=True).stdout
    best = None
    for line in csv.splitlines()[1:]:
        parts = line.rsplit(",", 3)
        if parts[1] != "H":
            continue
        x, v = float(parts[2]), float(parts[3])
        if best is None or abs(x - f) < abs(best[0] - f):
            best = (x, v)
    return best[1]


def fence_contrast(img, period, phase_centre):
    """Signed fundamental along the middle row, relative to the slat centres."""
    row = img[img.shape[0] // 2, :, 0]
    x = np.arange(row.size) + 0.5
    return 2.0 / row.size * float(np.sum(row * np.cos(2 * math.pi * (x - phase_centre) / period)))


def wheel_phase(img, centre, radius, spokes):
    """(angle of the spoke pattern in turns, mod 1/spokes; amplitude) of the S-th harmonic."""
    n = 2048
    th = (np.arange(n) + 0.5) / n
    xs = centre[0] + radius * np.cos(2 * math.pi * th) - 0.5
    ys = centre[1] + radius * np.sin(2 * math.pi * th) - 0.5
    x0, y0 = np.floor(xs).astype(int), np.floor(ys).astype(int)
    fx, fy = xs - x0, ys - y0
    ch = img[:, :, 0]
    v = (ch[y0, x0] * (1 - fx) * (1 - fy) + ch[y0, x0 + 1] * fx * (1 - fy) +
         ch[y0 + 1, x0] * (1 - fx) * fy + ch[y0 + 1, x0 + 1] * fx * fy)
    c = complex(np.sum(v * np.exp(-2j * math.pi * spokes * th))) * 2 / n
    return -cmath.phase(c) / (2 * math.pi * spokes), abs(c)


def wrap(d, spokes):
    p = 1.0 / spokes
    return (d + p / 2) % p - p / 2


def main():
    accumcl, frames = sys.argv[1], sys.argv[2]
    period, x0, accel, duty = 16.0, 0.0, 16.0, 0.5
    print("### Picket fence: residual contrast (signed)\n")
    print("| figure | filter | slats/frame | measured (256 passes) | exact | predicted H_t(v/P) |")
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    still = fence_contrast(read_exr(os.path.join(frames, "fence_box.0000.exr")), period,
                           x0 + duty * period / 2)
    rows = [("a", "box:width=0.5", 0), ("b", "box:width=0.5", 1), ("c", "box:width=0.5", 2),
            ("d", "box:width=0.5", 3), ("e", "box:width=0.5", 5), ("f", "gaussian", 3)]
    for fig, spec, k in rows:
        name = "fence_box" if spec.startswith("box") else "fence_gaussian"
        img = read_exr(os.path.join(frames, "%s.%04d.exr" % (name, k)))
        centre = x0 + 0.5 * accel * k * k + duty * period / 2
        measured = fence_contrast(img, period, centre) / still
        exact_img = read_exr(os.path.join(frames, "%s_exact.%04d.exr" % (name, k)))
        exact = fence_contrast(exact_img, period, centre) / still
        predicted = filter_response(accumcl, spec, float(k))
        print("| 5%s | %s | %d | %+.3f | %+.4f | %+.3f |" % (fig, spec, k, measured, exact,
                                                           predicted))

    print("\n### Wagon wheel: apparent rotation per frame\n")
    spokes, omega, centre, radius = 8, 0.1125, (128.0, 128.0), 60.0
    comb = read_exr(os.path.join(frames, "wheel_comb.0000.exr"))
    _, amp0 = wheel_phase(comb, centre, radius, spokes)
    print("True rotation %.4f turns/frame = %.2f spoke periods; sampled once per frame it aliases "
          "to %+.4f turns/frame.\n" % (omega, omega * spokes, wrap(omega, spokes)))
    print("| filter | measured rotation (turns/frame, mean of 23 steps) | spread | "
          "spoke contrast vs still | predicted H_t(%.2f) |" % (omega * spokes))
    print("| --- | ---: | ---: | ---: | ---: |")
    for name, spec in (("wheel_comb", "comb"), ("wheel_box", "box:width=0.5"),
                       ("wheel_gaussian", "gaussian")):
        phases, amps = [], []
        for k in range(24):
            a, m = wheel_phase(read_exr(os.path.join(frames, "%s.%04d.exr" % (name, k))), centre,
                               radius, spokes)
            phases.append(a)
            amps.append(m / amp0)
        steps = [wrap(phases[i + 1] - phases[i], spokes) for i in range(23)]
        predicted = 1.0 if spec == "comb" else filter_response(accumcl, spec, omega * spokes)
        print("| %s | %+.4f | %.4f | %.3f | %+.3f |" % (spec, float(np.mean(steps)),
                                                   float(np.std(steps)), float(np.mean(amps)),
                                                   predicted))


if __name__ == "__main__":
    main()
