#!/usr/bin/env bash
# 3D: accumcl against Mesa's llvmpipe, both sides in one run
# (docs/performance.md, "3D: accumcl against llvmpipe").
#
#   tests/bench/mesh_vs_llvmpipe.sh [BUILD_DIR] [FRAMES]
#
# Writes the Utah teapot refined to 102 080 triangles (examples/make_teapot.py
# --segments 40) and two 1024 x 768 scenes into BUILD_DIR/bench-3d/:
#   (a) teapot_spin.json: the lit teapot spinning (0.02 turns per frame);
#   (b) teapot_still.json: the same teapot still, a small cube moving in front.
# Then, for each: mesh_vs_llvmpipe (accumcl's Renderer and llvmpipe through
# OSMesa in one process: 16 passes, one sample per pass, unorm8 colour,
# snorm16 glAccum; median ms per frame after a warm-up frame) and the command
# `accumcl render` of the same scene (wall time of the whole command for
# FRAMES + 1 frames, start-up, OBJ parsing and PNG writing included).
set -euo pipefail
here="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$here/build}"
frames="${2:-3}"
bench="$build/tests/bench/mesh_vs_llvmpipe"
accumcl="$build/accumcl"
for p in "$bench" "$accumcl"; do
  [ -x "$p" ] || { echo "mesh_vs_llvmpipe.sh: $p is not built (cmake --build $build --target accumcl_cli mesh_vs_llvmpipe)" >&2; exit 1; }
done
out="$build/bench-3d"
mkdir -p "$out"
[ -s "$out/teapot_40.obj" ] || /usr/bin/python3 "$here/examples/make_teapot.py" "$out/teapot_40.obj" --segments 40

common='"width": 1024, "height": 768, "background": [0.08, 0.08, 0.1],
  "camera": { "type": "perspective", "yfov": 40, "near": 1, "far": 30,
              "position": [0, 2.4, 8], "target": [0, 1.1, 0], "up": [0, 1, 0] },
  "light_model": { "ambient": [0.2, 0.2, 0.2] },
  "lights": [ { "position": [0, 3, 3, 0], "diffuse": [1, 1, 1], "specular": [1, 1, 1] },
              { "position": [-4, 1, -2, 1], "diffuse": [0.3, 0.3, 0.4], "specular": [0.3, 0.3, 0.3] } ]'
teapot='{ "type": "mesh", "path": "teapot_40.obj", "scale": [0.8, 0.8, 0.8], "shading": "smooth",
      "material": { "ambient": [0.1745, 0.01175, 0.01175], "diffuse": [0.61424, 0.04136, 0.04136],
                    "specular": [0.727811, 0.626959, 0.626959], "shininess": 76.8 }'
cat > "$out/teapot_spin.json" <<JSON
{ "frames": [0, $frames], $common,
  "objects": [ $teapot, "motion": { "angular_velocity": 0.02, "axis": [0, 1, 0] } } ] }
JSON
cat > "$out/teapot_still.json" <<JSON
{ "frames": [0, $frames], $common,
  "objects": [ $teapot },
    { "type": "mesh", "translation": [-1.2, 1.4, 3.5], "color": [0.2, 0.8, 1.0], "lit": false,
      "positions": [[-0.15, -0.15, 0.15], [0.15, -0.15, 0.15], [0.15, 0.15, 0.15], [-0.15, 0.15, 0.15],
                    [-0.15, -0.15, -0.15], [0.15, -0.15, -0.15], [0.15, 0.15, -0.15], [-0.15, 0.15, -0.15]],
      "indices": [[0, 1, 2], [0, 2, 3], [5, 4, 7], [5, 7, 6], [1, 5, 6], [1, 6, 2],
                  [4, 0, 3], [4, 3, 7], [3, 2, 6], [3, 6, 7], [4, 5, 1], [4, 1, 0]],
      "motion": { "velocity": [0.3, 0, 0] } } ] }
JSON

opts=(--samples 16 --color unorm8 --accum snorm16 --spatial box:width=1 --spatial-samples 1)
echo "== 3D: accumcl against llvmpipe ($(nproc) CPUs; $(date -u +%F))"
for s in teapot_spin teapot_still; do
  echo
  "$bench" "$out/$s.json" --passes 16 --frames "$frames"
  t0=$(date +%s.%N)
  "$accumcl" render "$out/$s.json" "${opts[@]}" --out "$out/${s}_####.png" >/dev/null 2>"$out/$s.err" ||
    { echo "  accumcl render failed:"; cat "$out/$s.err"; continue; }
  t1=$(date +%s.%N)
  awk -v a="$t0" -v b="$t1" -v n="$((frames + 1))" \
    'BEGIN { printf "  accumcl render (the command, %d frames, start-up and PNGs included): %.2f s, %.0f ms/frame\n", n, b - a, 1000 * (b - a) / n }'
done
