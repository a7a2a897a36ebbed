#!/usr/bin/env bash
# The paper's Figure 5 as a 3D scene (examples/fence_3d.json): white pickets
# seen from a car accelerating along the fence, frame k passing k pickets per
# frame. Renders frames 0-5 with the 180-degree box shutter and with the
# Gaussian (64 passes, as fence_demo.sh renders the 2D fence), then measures
# the fence's signed contrast per frame against the filter's H(f)
# (examples/fence_3d_contrast.py; docs/paper.md).
# Usage: fence_3d.sh ACCUMCL OUTDIR
set -euo pipefail
accumcl="$1"
out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$out"
[ -s "$here/fence_3d.obj" ] || /usr/bin/python3 "$here/make_fence_3d.py" "$here/fence_3d.obj"
"$accumcl" render "$here/fence_3d.json" --filter box:width=0.5 --samples 64 --quiet \
  --out "$out/fence_3d_box.####.exr"
"$accumcl" render "$here/fence_3d.json" --filter gaussian --samples 64 --quiet \
  --out "$out/fence_3d_gaussian.####.exr"
/usr/bin/python3 "$here/fence_3d_contrast.py" "$accumcl" "$out"
