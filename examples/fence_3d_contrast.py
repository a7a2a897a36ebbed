#!/usr/bin/python3
"""The 3D picket fence's signed contrast per frame (docs/paper.md, Figure 5
as a 3D scene), from the frames examples/fence_3d.sh renders.

Usage: fence_3d_contrast.py ACCUMCL FRAME_DIR

The fence of examples/fence_3d.json stands parallel to the image plane at
distance 4, so every picket has the same period on screen: P = 0.15 units
times s = (height / 2) / (4 tan(yfov / 2)) px per unit (16.0 px). The camera
moves right by 0.15 k^2 / 2 units at frame k (acceleration 0.15 units per
frame^2: k pickets per frame), so the pickets' centres are at
x = width/2 + (x0 + 0.0375 - 0.075 k^2) s. The contrast is the fundamental
along the middle row projected onto that phase, relative to the still frame
0 (+1: the fence as it stands, 0: grey, negative: reversed, the pickets drawn
where the gaps are); the prediction is the filter's H(f) at f = k pickets
per frame, from `accumcl filters --csv`.
"""
import json
import math
import os
import subprocess
import sys

import re

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from analyze_paper import filter_response as response  # noqa: E402

PIXEL = re.compile(r"\s*Pixel \((\d+), (\d+)\):\s*(.*)")


def middle_row(path, width, height):
    """Row height / 2 of an image's first channel, through `oiiotool --dumpdata`."""
    y = height // 2
    out = subprocess.run(["oiiotool", "--dumpdata:empty=1", path], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    row = np.zeros(width)
    for line in out[1:]:
        p = PIXEL.match(line)
        if p and int(p.group(2)) == y:
            row[int(p.group(1))] = float(p.group(3).split()[0])
    return row


def contrast(row, period_px, centre_px):
    x = np.arange(row.size) + 0.5
    return 2.0 / row.size * float(np.sum(row * np.cos(2 * math.pi * (x - centre_px) / period_px)))


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    accumcl, frames = sys.argv[1], sys.argv[2]
    scene = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "fence_3d.json")))
    w, h = scene["width"], scene["height"]
    cam = scene["camera"]
    s = (h / 2) / (4 * math.tan(math.radians(cam["yfov"]) / 2))
    period = 0.15
    accel = cam["motion"]["acceleration"][0]
    print("fence period on screen: %.3f px" % (period * s))
    print()
    print("| filter | pickets/frame | measured (64 passes) | predicted H(f) |")
    print("| --- | ---: | ---: | ---: |")
    for spec, name in (("box:width=0.5", "box"), ("gaussian", "gaussian")):
        still = None
        for k in range(6):
            img = middle_row(os.path.join(frames, "fence_3d_%s.%04d.exr" % (name, k)), w, h)
            centre = w / 2 + (-4 + 0.0375 - 0.5 * accel * k * k) * s
            c = contrast(img, period * s, centre)
            if still is None:
                still = c
            print("| %s | %d | %+.3f | %+.3f |" % (spec, k, c / still, response(accumcl, spec, accel * k / period)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
