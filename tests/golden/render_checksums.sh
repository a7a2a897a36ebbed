#!/usr/bin/env bash
# Bit-identity guard for refactoring: renders every example scene
# (examples/*.json) and the mixed scene beside this script (every object type
# at once) as float OpenEXR files, and compares their pixels' SHA-1 sums with
# checksums.txt. What it covers:
#
# - picket_fence, star, wagon_wheel and mixed through every temporal filter,
#   both pass paths (multi-pass and --fused), every accumulation format, both
#   colour formats, snorm16 saturating, the T-buffer and --joint;
# - every example scene at one frame (the 1080p ones at 4 passes and one
#   spatial sample, to keep the cost down), multi-pass, fused 8-bit snorm16
#   and --integrate exact;
# - --integrate exact (box, triangle and Gaussian filters, with a rolling
#   shutter), --rolling-shutter on every path (multi-pass, fused, T-buffer,
#   --joint, --samples auto, exact), --samples auto (default and coarse
#   tolerances, every format), --full;
# - the frame in bands of rows (ACCUMCL_MAX_ALLOC_BYTES, docs/reliability.md
#   "Bands"): 3-row bands off the 16-row grid and 32-row bands on it, for
#   every path that tiles; the script checks that the note saying so appeared;
# - --split passes under `mpirun -n 2` (docs/cluster.md), where mpirun exists
#   (without MPI, --split passes renders in one process: nothing is split).
#
# Beside the recorded sums it checks what the documentation promises bit for
# bit on any device (docs/render.md, docs/reliability.md): a frame in bands
# equals the untiled one, --full equals the culled render, --fused equals the
# multi-pass render for the integer formats (snorm16, unorm8 colour, the
# T-buffer), and --split passes with snorm16 equals one process. Those are
# checked even where no sums are recorded.
#
#   render_checksums.sh ACCUMCL [--write] [--no-mpi]
#
# Exit status: 0 every render bit-identical to the sums recorded for the
# device; 1 a render differs, fails, or no OpenCL device opens (an empty
# device list is a failure, not a skip); 77 (ctest's SKIP_RETURN_CODE) when
# checksums.txt has no sums for the device the renders ran on: the sums are
# of one OpenCL device's arithmetic, and another CPU's rounding is no
# regression.
#
# The device is the one the renders use: the default of `accumcl devices`
# (ACCUMCL_DEVICE, else the first CPU device), passed to each render as
# --device; its sums are keyed by its name and driver version, not by its
# index, so another device listed first or ACCUMCL_DEVICE picking it by
# another index finds the same block.
#
# --write records the sums of that device (do that only from a build whose
# output is known to be right), replacing its block and keeping the other
# devices'. --no-mpi leaves out the --split cases (the sanitizer build, whose
# ranks would report Open MPI's leaks); without mpirun they are left out with
# a line saying so.
#
# Pixel sums come from `oiiotool --hash` (SHA-1 of the pixels, not of the
# file), so metadata and compression do not matter.
set -euo pipefail
export LC_ALL=C  # one sort order for the recorded and the new sums
skip=77
usage() { echo "usage: render_checksums.sh ACCUMCL [--write] [--no-mpi]" >&2; exit 2; }
[ $# -ge 1 ] || usage
accumcl="$1"; shift
mode="check"; mpi="yes"
for a in "$@"; do
  case "$a" in
    --write) mode="write" ;;
    --no-mpi) mpi=no ;;
    *) usage ;;
  esac
done
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
sums="$here/checksums.txt"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
fail() { echo "FAILED: $*"; exit 1; }

# ---- the device the renders run on ------------------------------------------
if ! "$accumcl" devices > "$work/devices.txt" 2> "$work/devices.err"; then
  fail "no OpenCL device opens: accumcl devices: $(head -c 400 "$work/devices.err")"
fi
# A warning here is a bad ACCUMCL_DEVICE, which the renders would refuse.
if [ -s "$work/devices.err" ]; then fail "accumcl devices: $(head -c 400 "$work/devices.err")"; fi
line="$(grep -m1 -E '^ *\[[0-9]+\]\* ' "$work/devices.txt" || true)"
[ -n "$line" ] || fail "accumcl devices lists no device (no default marked with '*'): $(head -c 400 "$work/devices.txt")"
index="$(sed -E 's/^ *\[([0-9]+)\].*/\1/' <<< "$line")"
name="$(sed -E 's/^ *\[[0-9]+\]\* +//; s/ +$//' <<< "$line")"
driver="$(grep -A1 -F -x -- "$line" "$work/devices.txt" | sed -n '2s/.*, driver //p')"
[ -n "$name" ] || fail "the default device has an empty name: '$line'"
device="$name, driver ${driver:-unknown}"

have_mpi=no
if [ "$mpi" = yes ] && command -v mpirun > /dev/null; then have_mpi=yes; fi
mpirun2="mpirun --allow-run-as-root --oversubscribe -n 2"

# ---- the cases ----------------------------------------------------------------
# One line per render, KEY|PREFIX|ARGS (PREFIX: environment assignments or a
# launcher in front of accumcl); one line per promised equality, KEY KEY.
cases="$work/cases"; pairs="$work/pairs"
: > "$cases"; : > "$pairs"
add() { echo "$1|$2|$3" >> "$cases"; }
same() { echo "$1 $2" >> "$pairs"; }
ex="$root/examples"

filters="comb box:width=0.5 triangle gaussian bspline catmull-rom mitchell lanczos"
for scene in "$ex/picket_fence.json:3" "$ex/star.json:0" "$ex/wagon_wheel.json:5" "$here/mixed.json:1"; do
  file="${scene%:*}"; frame="${scene##*:}"
  name="$(basename "$file" .json)"
  common="$file --frames $frame --quiet"
  for f in $filters; do
    add "$name.filter.$f" "" "$common --samples 8 --spatial-samples 4 --filter $f"
  done
  for path in multi fused; do
    extra=""; [ "$path" = fused ] && extra="--fused"
    for acc in fp32 fp64 fp32c fp16 snorm16; do
      add "$name.$acc.$path" "" "$common --samples 8 --spatial-samples 4 --filter gaussian --weighting importance --points sobol --accum $acc $extra"
    done
    add "$name.unorm8.$path" "" "$common --samples 8 --spatial-samples 4 --filter triangle --points jitter --color unorm8 $extra"
    add "$name.tbuffer.$path" "" "$common --samples 4 --spatial-samples 4 --filter gaussian --weighting importance --hardware tbuffer:4 $extra"
    add "$name.saturate.$path" "" "$common --samples 8 --spatial-samples 4 --filter catmull-rom --accum snorm16 --color unorm8 --overflow saturate $extra"
    add "$name.joint.$path" "" "$common --samples 8 --filter box --points random --seed 3 --joint $extra"
  done
  # docs/render.md: --fused equals the multi-pass frames bit for bit for the
  # integer formats.
  for k in snorm16 unorm8 tbuffer saturate; do same "$name.$k.multi" "$name.$k.fused"; done
  # Exact integration and --samples auto.
  add "$name.exact.box" "" "$common --integrate exact --filter box:width=0.5 --spatial-samples 1"
  # (The mixed scene's Gaussian takes 20 s exactly: its triangle is below.)
  [ "$name" = mixed ] ||
    add "$name.exact.gaussian" "" "$common --integrate exact --filter gaussian --spatial-samples 1"
  add "$name.auto" "" "$common --samples auto:1/64 --max-samples 32 --spatial-samples 4 --filter gaussian --integrate passes"
  add "$name.auto.choose" "" "$common --samples auto:1/64 --max-samples 32 --spatial-samples 4 --filter gaussian"
  add "$name.rolling.multi" "" "$common --samples 8 --spatial-samples 4 --filter gaussian --rolling-shutter 1"
done

# Every other example scene, at one frame.
for scene in "$ex/fence_1080p.json:3" "$ex/fence_objects_1080p.json:3" "$ex/sprite_1080p.json:3" \
             "$ex/resample_480fps.json:10" "$ex/rolling_shutter.json:1" "$ex/wagon_wheel_240fps.json:100"; do
  file="${scene%:*}"; frame="${scene##*:}"
  name="$(basename "$file" .json)"
  common="$file --frames $frame --quiet"
  case "$name" in
    *1080p*) q="--samples 4 --spatial-samples 1" ;;
    *) q="--samples 8 --spatial-samples 4" ;;
  esac
  add "$name.multi" "" "$common $q --filter gaussian"
  add "$name.snorm16.unorm8.fused" "" "$common $q --filter triangle --accum snorm16 --color unorm8 --fused"
  add "$name.exact" "" "$common --integrate exact --filter box:width=0.5 --spatial-samples 1"
done
# The 3D examples (the triangle pipeline; exact integration does not reach
# meshes), at one frame: multi-pass, and the integer formats fused, which
# equal the multi-pass frames bit for bit.
for scene in "$ex/dof_3d.json:0" "$ex/fence_3d.json:3" "$ex/teapot_3d.json:2"; do
  file="${scene%:*}"; frame="${scene##*:}"
  name="$(basename "$file" .json)"
  common="$file --frames $frame --quiet --samples 8 --spatial-samples 1"
  add "$name.multi" "" "$common --filter gaussian"
  add "$name.snorm16.unorm8.multi" "" "$common --filter triangle --accum snorm16 --color unorm8"
  add "$name.snorm16.unorm8.fused" "" "$common --filter triangle --accum snorm16 --color unorm8 --fused"
  same "$name.snorm16.unorm8.multi" "$name.snorm16.unorm8.fused"
done
for f in "$ex"/*.json; do
  grep -q -F "|$f " "$cases" || fail "example scene $f is not rendered here: add it"
done

# Every path of the mixed scene (every object type) with a rolling shutter,
# exact integration with and without one, --samples auto, --full.
mixed="$here/mixed.json --frames 1 --quiet"
rs="--rolling-shutter 1"
rolling="$ex/rolling_shutter.json --frames 1 --quiet --filter box:width=0.05"
for s in "mixed|$mixed --filter gaussian" "rs|$rolling"; do
  n="${s%%|*}"; c="${s#*|}"
  add "$n.rs.multi" "" "$c --samples 8 --spatial-samples 4 $rs"
  add "$n.rs.fused" "" "$c --samples 8 --spatial-samples 4 $rs --fused"
  add "$n.rs.snorm16.unorm8.multi" "" "$c --samples 8 --spatial-samples 4 $rs --accum snorm16 --color unorm8"
  add "$n.rs.snorm16.unorm8.fused" "" "$c --samples 8 --spatial-samples 4 $rs --accum snorm16 --color unorm8 --fused"
  same "$n.rs.snorm16.unorm8.multi" "$n.rs.snorm16.unorm8.fused"
  add "$n.rs.tbuffer" "" "$c --samples 4 --spatial-samples 4 --weighting importance --hardware tbuffer:4 $rs"
  add "$n.rs.joint" "" "$c --samples 8 --joint --points random --seed 5 $rs"
  add "$n.rs.auto" "" "$c --samples auto:1/64 --max-samples 32 --spatial-samples 4 $rs --integrate passes"
  add "$n.rs.auto.choose" "" "$c --samples auto:1/64 --max-samples 32 --spatial-samples 4 $rs"
  add "$n.rs.exact" "" "$c --integrate exact --spatial-samples 1 $rs"
  add "$n.rs.full" "" "$c --samples 8 --spatial-samples 4 $rs --full"
  same "$n.rs.multi" "$n.rs.full"
done
add mixed.exact.triangle "" "$mixed --integrate exact --filter triangle --spatial-samples 1"
add mixed.exact.s4 "" "$mixed --integrate exact --filter box:width=0.5 --spatial-samples 4"
add mixed.auto.default "" "$mixed --samples auto --max-samples 64 --spatial-samples 4 --filter gaussian --integrate passes"
add mixed.auto.default.choose "" "$mixed --samples auto --max-samples 64 --spatial-samples 4 --filter gaussian"
# (--samples auto accumulates in fp64 from an fp32 colour buffer only.)
add mixed.auto.sobol "" "$mixed --samples auto:1/64 --max-samples 32 --spatial-samples 4 --filter triangle --points sobol --weighting importance --integrate passes"
add mixed.auto.joint "" "$mixed --samples auto:1/64 --max-samples 32 --filter box --joint --seed 7"
add mixed.full "" "$mixed --samples 8 --spatial-samples 4 --filter gaussian --weighting importance --points sobol --accum fp32 --full"
same mixed.fp32.multi mixed.full

# The frame in bands: 3-row bands (off the 16-row grid) at 4000 bytes a
# buffer, 32- or 16-row bands (on it) at 40000, each equal to the untiled
# render of the same case. (--samples auto keeps the frame whole.)
for limit in 4000 40000; do
  ks="fp32.multi fp32.fused fp64.fused unorm8.multi tbuffer.multi joint.multi exact.box"
  [ "$limit" = 4000 ] && ks="$ks snorm16.multi fp16.multi unorm8.fused tbuffer.fused saturate.fused joint.fused"
  for k in $ks; do
    args="$(grep -m1 "^mixed\.$k|" "$cases" | cut -d'|' -f3)"
    add "mixed.$k.bands$limit" "ACCUMCL_MAX_ALLOC_BYTES=$limit" "$args"
    same "mixed.$k" "mixed.$k.bands$limit"
  done
  for k in rs.multi rs.fused rs.exact; do
    args="$(grep -m1 "^mixed\.$k|" "$cases" | cut -d'|' -f3)"
    add "mixed.$k.bands$limit" "ACCUMCL_MAX_ALLOC_BYTES=$limit" "$args"
    same "mixed.$k" "mixed.$k.bands$limit"
  done
done
add mixed.full.bands4000 "ACCUMCL_MAX_ALLOC_BYTES=4000" "$(grep -m1 '^mixed\.full|' "$cases" | cut -d'|' -f3)"
same mixed.full mixed.full.bands4000

# --split passes under mpirun: snorm16 equals one process bit for bit; fp32
# and fp64 add the ranks' blocks with one rounding each (their own sums).
for k in snorm16.multi unorm8.multi fp32.multi fp64.fused; do
  args="$(grep -m1 "^mixed\.$k|" "$cases" | cut -d'|' -f3)"
  add "mixed.$k.split" "$mpirun2" "$args --split passes"
done
same mixed.snorm16.multi mixed.snorm16.multi.split
add mixed.snorm16.multi.split.bands4000 "ACCUMCL_MAX_ALLOC_BYTES=4000 $mpirun2" \
    "$(grep -m1 '^mixed\.snorm16\.multi|' "$cases" | cut -d'|' -f3) --split passes"
same mixed.snorm16.multi mixed.snorm16.multi.split.bands4000
add rs.rs.snorm16.unorm8.split "$mpirun2" "$(grep -m1 '^rs\.rs\.snorm16\.unorm8\.multi|' "$cases" | cut -d'|' -f3) --split passes"
same rs.rs.snorm16.unorm8.multi rs.rs.snorm16.unorm8.split

dupes="$(cut -d'|' -f1 "$cases" | sort | uniq -d)"
[ -z "$dupes" ] || fail "case names used twice: $dupes"
if [ "$have_mpi" = no ]; then
  [ "$mode" = write ] && fail "--write needs every case: --split needs mpirun (and no --no-mpi)"
  n_mpi="$(grep -c '|[^|]*mpirun' "$cases" || true)"
  grep -v '|[^|]*mpirun' "$cases" > "$cases.kept" || true
  mv "$cases.kept" "$cases"
  echo "note: $n_mpi --split cases left out ($([ "$mpi" = no ] && echo "--no-mpi" || echo "no mpirun on PATH"))"
fi

# ---- render -------------------------------------------------------------------
render_one() {  # N|KEY|PREFIX|ARGS
  local n key prefix args
  IFS='|' read -r n key prefix args <<< "$1"
  # shellcheck disable=SC2086
  if ! env $prefix "$accumcl" render $args --device "$index" --exr-compression none --out "$work/$n.exr" \
       > /dev/null 2> "$work/$n.err"; then
    echo "render failed: $key: $(head -c 400 "$work/$n.err")" > "$work/$n.failed"
  elif [[ "$prefix" == *ACCUMCL_MAX_ALLOC_BYTES* ]] && ! grep -q "rendering each frame in" "$work/$n.err"; then
    echo "not rendered in bands: $key ($prefix): $(head -c 400 "$work/$n.err")" > "$work/$n.failed"
  fi
}
export -f render_one
export accumcl work index
awk '{print NR "|" $0}' "$cases" | xargs -P "$(nproc)" -d '\n' -I{} bash -c 'render_one "$1"' _ {}
if ls "$work"/*.failed > /dev/null 2>&1; then
  cat "$work"/*.failed
  fail "$(ls "$work"/*.failed | wc -l) of $(wc -l < "$cases") renders failed"
fi
# One oiiotool for all of them: "FILE : ..." then "    SHA-1: X".
(cd "$work" && awk '{print NR ".exr"}' "$cases" | xargs oiiotool --hash) |
  awk '/^[0-9]+\.exr/ {f = $1; sub(/\.exr$/, "", f)} /SHA-1: / {print f " " $2}' | sort -n > "$work/hashes"
awk -F'|' '{print NR " " $1}' "$cases" > "$work/keys"
join -j1 <(sort -k1,1 "$work/keys") <(sort -k1,1 "$work/hashes") | awk '{print $3 "  " $2}' | sort -k2 > "$work/got.txt"
[ "$(wc -l < "$work/got.txt")" -eq "$(wc -l < "$cases")" ] ||
  fail "$(wc -l < "$work/got.txt") pixel sums for $(wc -l < "$cases") renders"

# ---- the equalities the documentation promises, on any device -------------------
bad=0; checked=0
while read -r a b; do
  ha="$(awk -v k="$a" '$2 == k {print $1}' "$work/got.txt")"
  hb="$(awk -v k="$b" '$2 == k {print $1}' "$work/got.txt")"
  if [ -z "$ha" ] || [ -z "$hb" ]; then continue; fi  # a --split case left out
  checked=$((checked + 1))
  if [ "$ha" != "$hb" ]; then echo "differ, but should be bit-identical: $a $b"; bad=1; fi
done < "$pairs"
[ "$bad" = 0 ] || fail "renders the documentation says are bit-identical differ on '$device'"
echo "$checked pairs of renders bit-identical as documented (bands, --full, --fused, --split)"

# ---- the recorded sums ------------------------------------------------------------
# checksums.txt holds one block per device: a "# device: NAME, driver V"
# line, then that device's sums.
block_of() { awk -v d="$1" '/^# device: /{on = (substr($0, 11) == d); next} on' "$sums"; }
if [ "$mode" = write ]; then
  others="$(awk -v d="$device" '/^# device: /{on = (substr($0, 11) != d)} on' "$sums" 2>/dev/null || true)"
  { [ -n "$others" ] && echo "$others"; echo "# device: $device"; cat "$work/got.txt"; } > "$sums.new"
  mv "$sums.new" "$sums"
  echo "wrote $(wc -l < "$work/got.txt") checksums for '$device' to $sums"
  exit 0
fi
want="$(block_of "$device")"
if [ -z "$want" ]; then
  echo "SKIPPED: no checksums recorded for '$device' (recorded: $(sed -n 's/^# device: //p' "$sums" | paste -sd ';'))"
  exit "$skip"
fi
if [ "$have_mpi" = no ]; then
  want="$(grep -v -E '\.split(\.|$)' <<< "$want")"
fi
if diff <(echo "$want") "$work/got.txt" > "$work/diff.txt"; then
  echo "$(wc -l < "$work/got.txt") renders bit-identical to the checksums recorded for '$device'"
else
  echo "renders differ from the checksums recorded for '$device' (< recorded, > now):"
  cat "$work/diff.txt"
  exit 1
fi
