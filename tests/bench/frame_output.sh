#!/bin/sh
# What writing frames costs, both sides in one run (docs/performance.md,
# "Writing frames"):
#   tests/bench/frame_output.sh [BUILD_DIR] [FRAMES] [ROUNDS]
# 1. Each encoding alone (bench_frame_output): every EXR compression (and
#    --exr-half for an 8-bit frame) and every PNG level, on frame 0 of
#    examples/sprite_1080p.json at 32 passes (float, and --color unorm8) and
#    of the examples fence_objects_1080p, wagon_wheel and picket_fence.
# 2. End to end: `accumcl render examples/sprite_1080p.json --samples 32
#    --frames 0-(FRAMES-1)` (24 by default) with the default output and with
#    each other one, into a RAM disk ($FRAME_OUTPUT_DIR, default
#    /dev/shm/accumcl_frame_output), ROUNDS rounds (3 by default) of every
#    command in turn so that a change of the machine's load falls on all
#    alike: min and median wall seconds, the median's ratio to
#    --exr-compression none and to the PNG default, and the bytes of the
#    frames. BASELINE_CLI=/path/to/accumcl adds that binary's default EXR
#    and PNG outputs (an older build) to the rounds; SKIP_ENCODE=1 leaves
#    part 1 out; ONLY="default|none|png default" runs only those commands.
# The load average is printed at the start and the end.
set -eu
build=${1:-build}
frames=${2:-24}
rounds=${3:-3}
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$build" && pwd)
cli=$build/accumcl
bench=$build/tests/bench/bench_frame_output
dir=${FRAME_OUTPUT_DIR:-/dev/shm/accumcl_frame_output}
[ -x "$cli" ] && [ -x "$bench" ] || {
  echo "frame_output.sh: build accumcl_cli and bench_frame_output first (cmake --build $build --target accumcl_cli bench_frame_output)" >&2
  exit 1
}
rm -rf "$dir"
mkdir -p "$dir/frames"
echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg); $(nproc) cores"

# --- 1. each encoding alone (SKIP_ENCODE=1 leaves it out) ---
if [ -z "${SKIP_ENCODE:-}" ]; then
cd "$here/examples"
"$cli" render sprite_1080p.json --samples 32 --frames 0 --quiet --exr-compression none --out "$dir/frames/sprite_1080p.exr"
"$cli" render sprite_1080p.json --samples 32 --frames 0 --quiet --exr-compression none --color unorm8 \
  --out "$dir/frames/sprite_1080p_unorm8.exr"
for s in fence_objects_1080p wagon_wheel picket_fence; do
  "$cli" render $s.json --frames 0 --quiet --exr-compression none --out "$dir/frames/$s.exr"
done
cd "$here"
echo
echo "## Each encoding alone (bench_frame_output, into memory)"
echo
"$bench" --reps 5 "$dir/frames/sprite_1080p.exr" "$dir/frames/sprite_1080p_unorm8.exr" \
  "$dir/frames/fence_objects_1080p.exr" "$dir/frames/wagon_wheel.exr" "$dir/frames/picket_fence.exr"
fi

# --- 2. end to end ---
last=$((frames - 1))
# name|binary|output options (the pattern's extension comes first)
configs="default|$cli|exr
none|$cli|exr --exr-compression none
rle|$cli|exr --exr-compression rle
zips|$cli|exr --exr-compression zips
zip|$cli|exr --exr-compression zip
piz|$cli|exr --exr-compression piz
png default|$cli|png
png --png-level 6|$cli|png --png-level 6"
if [ -n "${BASELINE_CLI:-}" ]; then
  configs="$configs
baseline default|$BASELINE_CLI|exr
baseline png|$BASELINE_CLI|png"
fi
now() { date +%s.%N; }
times="$dir/times.txt"
: >"$times"
run() {  # name binary ext options...
  name=$1 bin=$2 ext=$3
  shift 3
  out="$dir/e2e/$(echo "$name" | tr -c 'a-z0-9\n' '_')"
  rm -rf "$out"
  mkdir -p "$out"
  t0=$(now)
  (cd "$here/examples" && "$bin" render sprite_1080p.json --samples 32 --frames 0-$last --quiet \
    --out "$out/f.####.$ext" "$@")
  t1=$(now)
  echo "$name|$(echo "$t1 - $t0" | bc)|$(du -cb "$out"/f.*."$ext" | tail -1 | cut -f1)" >>"$times"
}
# One warm-up run (PoCL's kernel cache, the page cache), then the rounds.
run warm-up "$cli" exr
: >"$times"
# Round r starts at the (r+1)-th command, so that no command is always the
# one after the warm-up or after the same neighbour. ONLY="name|name"
# keeps those commands (a quicker run for the targets: ONLY="default|none|png default").
if [ -n "${ONLY:-}" ]; then
  configs=$(echo "$configs" | awk -F'|' -v only="$ONLY" 'BEGIN { n = split(only, k, "|"); for (i = 1; i <= n; i++) keep[k[i]] = 1 } keep[$1]')
fi
count=$(echo "$configs" | wc -l)
r=0
while [ $r -lt "$rounds" ]; do
  shift_by=$((r % count))
  { echo "$configs" | tail -n +$((shift_by + 1)); [ $shift_by -gt 0 ] && echo "$configs" | head -n $shift_by; } |
    while IFS='|' read -r name bin opts; do
      # shellcheck disable=SC2086
      run "$name" "$bin" $opts
    done
  r=$((r + 1))
done
echo
echo "## End to end: $frames frames of examples/sprite_1080p.json at 32 passes into $dir, $rounds rounds"
echo
echo "$configs" | cut -d'|' -f1 >"$dir/order.txt"
python3 - "$times" "$dir/order.txt" <<'EOF'
import sys, statistics
rows = {}
order = []
for line in open(sys.argv[1]):
    name, wall, size = line.strip().split('|')
    if name not in rows:
        rows[name] = []
        order.append(name)
    rows[name].append((float(wall), int(size)))
order = [l.strip() for l in open(sys.argv[2]) if l.strip() in rows]
med = {n: statistics.median(w for w, _ in rows[n]) for n in order}
print("| output | wall s (min) | wall s (median) | / none | / png default | MB of frames |")
print("| --- | --- | --- | --- | --- | --- |")
for n in order:
    w = [x for x, _ in rows[n]]
    print(f"| {n} | {min(w):.2f} | {med[n]:.2f} | {med[n] / med['none']:.2f} | {med[n] / med['png default']:.2f} | {rows[n][-1][1] / 1e6:.1f} |")
EOF
echo
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
rm -rf "$dir"
