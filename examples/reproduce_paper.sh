#!/bin/sh
# Regenerates every figure and table of docs/paper.md:
#   Figure 3  the translating star with comb, box, triangle and Gaussian
#             temporal filters, as one contact sheet;
#   Figure 5  the picket fence from an accelerating car at 0, 1, 2, 3 and 5
#             slats per frame with a 180-degree box shutter, and with a
#             Gaussian at 3 slats per frame;
#   the wagon wheel with a box shutter and a Gaussian;
#   the measured fence contrast and wheel rotation beside H(f)'s prediction.
#
# Usage: examples/reproduce_paper.sh [BUILD_DIR] [OUT_DIR]
#   BUILD_DIR holds the accumcl binary (default: build), OUT_DIR receives the
#   PNG figures and paper_measurements.md's tables (default: out/paper, so
#   that a run leaves the tracked docs/img alone; `reproduce_paper.sh build
#   docs/img` refreshes the copies that docs/paper.md shows).
# Needs oiiotool (Debian: openimageio-tools) and /usr/bin/python3 with numpy.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(dirname "$here")
build=${1:-build}
case $build in /*) ;; *) build=$root/$build ;; esac
out=${2:-$root/out/paper}
accumcl=$build/accumcl
[ -x "$accumcl" ] || { echo "reproduce_paper.sh: no $accumcl (build first: make build)" >&2; exit 1; }
command -v oiiotool >/dev/null || { echo "reproduce_paper.sh: needs oiiotool (apt install openimageio-tools)" >&2; exit 1; }
mkdir -p "$out"
frames=$(mktemp -d "${TMPDIR:-/tmp}/accumcl-paper.XXXXXX")
trap 'rm -rf "$frames"' EXIT

render() { "$accumcl" render --quiet "$@"; }

echo "Figure 3: translating star (comb, box, triangle, gaussian)"
for f in comb box triangle gaussian; do
  n=128; [ $f = comb ] && n=1
  render "$here/star.json" --filter $f --samples $n --out "$out/star_$f.png"
done
oiiotool "$out/star_comb.png" "$out/star_box.png" "$out/star_triangle.png" "$out/star_gaussian.png" \
  --mosaic:pad=4 4x1 -o "$out/fig3_star.png"

echo "Figure 5: picket fence from an accelerating car"
render "$here/picket_fence.json" --filter box:width=0.5 --samples 256 --frames 0-5 \
  --out "$frames/fence_box.####.exr"
render "$here/picket_fence.json" --filter gaussian --samples 256 --frames 3 \
  --out "$frames/fence_gaussian.####.exr"
# The same frames integrated exactly (the N = infinity limit of the passes).
render "$here/picket_fence.json" --filter box:width=0.5 --integrate exact --frames 0-5 \
  --out "$frames/fence_box_exact.####.exr"
render "$here/picket_fence.json" --filter gaussian --integrate exact --frames 3 \
  --out "$frames/fence_gaussian_exact.####.exr"
for k in 0 1 2 3 5; do
  oiiotool "$frames/fence_box.000$k.exr" -d uint8 -o "$out/fence_box_$k.png"
done
oiiotool "$frames/fence_gaussian.0003.exr" -d uint8 -o "$out/fence_gaussian_3.png"
oiiotool "$out/fence_box_0.png" "$out/fence_box_1.png" "$out/fence_box_2.png" \
  "$out/fence_box_3.png" "$out/fence_box_5.png" "$out/fence_gaussian_3.png" \
  --mosaic:pad=4 1x6 -o "$out/fig5_fence.png"

echo "Wagon wheel: comb, box:width=0.5, gaussian"
render "$here/wagon_wheel.json" --filter comb --samples 1 --spatial-samples 4 --out "$frames/wheel_comb.####.exr"
render "$here/wagon_wheel.json" --filter box:width=0.5 --samples 64 --spatial-samples 4 --out "$frames/wheel_box.####.exr"
render "$here/wagon_wheel.json" --filter gaussian --samples 64 --spatial-samples 4 --out "$frames/wheel_gaussian.####.exr"
for f in comb box gaussian; do
  oiiotool "$frames/wheel_$f.0000.exr" "$frames/wheel_$f.0001.exr" "$frames/wheel_$f.0002.exr" \
    "$frames/wheel_$f.0003.exr" --mosaic:pad=4 4x1 -d uint8 -o "$out/wheel_$f.png"
done

echo "Measurements"
/usr/bin/python3 "$here/analyze_paper.py" "$accumcl" "$frames" | tee "$out/paper_measurements.md"
echo "figures and tables: $out"
