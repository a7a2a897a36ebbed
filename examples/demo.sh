#!/usr/bin/env bash
# The default example, run by `make demo`: lists the OpenCL devices, plots the
# temporal filters, and renders the picket-fence comparison of the paper.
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
echo "demo outputs are in $out"
