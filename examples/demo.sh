#!/usr/bin/env bash
# The default example, run by `make demo`: lists the OpenCL devices, plots the
# temporal filters, renders the picket-fence comparison of the paper and one
# frame of the star with --samples auto.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
accumcl="$build/accumcl"
out="$here/out/demo"
mkdir -p "$out"

echo "== OpenCL devices"
"$accumcl" devices

echo
echo "== Temporal filters"
"$accumcl" filters --plot "$out/filters.png"
echo "filter plot: $out/filters.png"

if [ -x "$here/examples/fence_demo.sh" ]; then
  echo
  echo "== Picket fence: box shutter against Gaussian"
  "$here/examples/fence_demo.sh" "$accumcl" "$out"
fi
echo
echo "== --samples auto: passes per tile until the error is at most 1/128 (a speed mode, not the hardware)"
# A quick one: the star at 4 spatial samples per pixel; the passes per tile
# go to star_auto.passes.exr beside the frame.
"$accumcl" render "$here/examples/star.json" --samples auto:1/128 --spatial-samples 4 \
  --out "$out/star_auto.exr" --verbose
echo
echo "demo outputs are in $out"
