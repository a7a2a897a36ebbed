#!/usr/bin/env bash
# Bit-identity guard for refactoring: renders every example scene (and the
# mixed scene beside this script, which has every object type) through every
# temporal filter, both paths (multi-pass and --fused), every accumulation
# format, both colour formats and the T-buffer, as float OpenEXR files, and
# compares their pixels' SHA-1 sums with checksums.txt.
#
#   render_checksums.sh ACCUMCL [--write]
#
# Pixel sums come from `oiiotool --hash` (SHA-1 of the pixels, not of the
# file), so metadata and compression do not matter.
#
# --write records the sums of the device found (do that only from a build
# whose output is known to be right), beside those of other devices. The sums
# are of one OpenCL device's arithmetic: when checksums.txt has none for the
# device found, the script says so and skips (exit 0) rather than fail on
# another CPU's rounding.
set -euo pipefail
accumcl="$1"
mode="${2:-check}"
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
sums="$here/checksums.txt"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

device="$("$accumcl" devices | grep -m1 -E '^\s*\[?0' || true)"
device="$(echo "$device" | tr -s ' ')"

cases="$work/cases"
: > "$cases"
add() { echo "$*" >> "$cases"; }
filters="comb box:width=0.5 triangle gaussian bspline catmull-rom mitchell lanczos"
for scene in "$root/examples/picket_fence.json:3" "$root/examples/star.json:0" \
             "$root/examples/wagon_wheel.json:5" "$here/mixed.json:1"; do
  file="${scene%:*}"; frame="${scene##*:}"
  name="$(basename "$file" .json)"
  common="$file --frames $frame --quiet"
  for f in $filters; do
    add "$name.filter.$f|$common --samples 8 --spatial-samples 4 --filter $f"
  done
  for path in multi fused; do
    extra=""; [ "$path" = fused ] && extra="--fused"
    for acc in fp32 fp64 fp32c fp16 snorm16; do
      add "$name.$acc.$path|$common --samples 8 --spatial-samples 4 --filter gaussian --weighting importance --points sobol --accum $acc $extra"
    done
    add "$name.unorm8.$path|$common --samples 8 --spatial-samples 4 --filter triangle --points jitter --color unorm8 $extra"
    add "$name.tbuffer.$path|$common --samples 4 --spatial-samples 4 --filter gaussian --weighting importance --hardware tbuffer:4 $extra"
    add "$name.saturate.$path|$common --samples 8 --spatial-samples 4 --filter catmull-rom --accum snorm16 --color unorm8 --overflow saturate $extra"
    add "$name.joint.$path|$common --samples 8 --filter box --points random --seed 3 --joint $extra"
  done
done

render_one() {
  local line="$1" key args
  key="${line%%|*}"; args="${line#*|}"
  # shellcheck disable=SC2086
  if ! "$accumcl" render $args --out "$work/$key.exr" >/dev/null 2>"$work/$key.err"; then
    echo "render failed: $key: $(cat "$work/$key.err")" >&2
  fi
  echo "$(oiiotool --hash "$work/$key.exr" | sed -n 's/.*SHA-1: //p')  $key"
}
export -f render_one
export accumcl work
xargs -P "$(nproc)" -d '\n' -I{} bash -c 'render_one "$@"' _ {} < "$cases" | sort -k2 > "$work/got.txt"

# checksums.txt holds one block per device: a "# device: NAME" line, then
# that device's sums.
block_of() { awk -v d="$1" '/^# device: /{on = (substr($0, 11) == d); next} on' "$sums"; }
if [ "$mode" = --write ]; then
  others="$(awk -v d="$device" '/^# device: /{on = (substr($0, 11) != d)} on' "$sums" 2>/dev/null || true)"
  { [ -n "$others" ] && echo "$others"; echo "# device: $device"; cat "$work/got.txt"; } > "$sums.new"
  mv "$sums.new" "$sums"
  echo "wrote $(wc -l < "$work/got.txt") checksums for '$device' to $sums"
  exit 0
fi
want="$(block_of "$device")"
if [ -z "$want" ]; then
  echo "SKIPPED: no checksums recorded for '$device' (recorded: $(sed -n 's/^# device: //p' "$sums" | paste -sd ';'))"
  exit 0
fi
if diff <(echo "$want") "$work/got.txt" > "$work/diff.txt"; then
  echo "$(wc -l < "$work/got.txt") renders bit-identical to the checksums recorded for '$device'"
else
  echo "renders differ from the checksums recorded for '$device':"
  cat "$work/diff.txt"
  exit 1
fi
