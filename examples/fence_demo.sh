#!/usr/bin/env bash
# The picket fence seen from an accelerating car (the paper's Figure 5): frame
# k moves at k slats per frame. A 180-degree box shutter aliases (at 3 slats per
# frame the posts appear where the gaps are); the Gaussian blurs them away.
# Usage: fence_demo.sh ACCUMCL OUTDIR
set -euo pipefail
accumcl="$1"
out="$2"
here="$(cd "$(dirname "$0")" && pwd)"
mkdir -p "$out"
"$accumcl" render "$here/picket_fence.json" --filter box:width=0.5 --samples 64 --quiet \
  --out "$out/fence_box.####.png"
"$accumcl" render "$here/picket_fence.json" --filter gaussian --samples 64 --quiet \
  --out "$out/fence_gaussian.####.png"
echo "fence frames (frame k = k slats per frame):"
echo "  box shutter (180 degrees): $out/fence_box.0000.png ... fence_box.0005.png"
echo "  Gaussian sigma=0.5:        $out/fence_gaussian.0000.png ... fence_gaussian.0005.png"
