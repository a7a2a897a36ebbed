#!/usr/bin/env bash
# accumcl under mpirun against one process, same run, same machine
# (docs/performance.md "MPI"): a 24-frame render (--split frames) and one
# frame at N = 4096 (--split passes), each as
#   1 process, PoCL on every core (what a plain run does),
#   1 process, PoCL on one core, and 2 ranks, PoCL on one core each
#     (the scaling of the MPI layer itself, cores held equal per rank),
# REPEATS times each (default 3), min and median of the wall time and of the
# render loop's time (the summary line's seconds). Then the speed-up S, the
# efficiency S/2, the serial fraction e = (1/S - 1/2) / (1 - 1/2) (Karp-Flatt)
# and the bytes the pass split gathers on rank 0 per frame.
#   bench_mpi.sh ACCUMCL [REPEATS] [WIDTH HEIGHT]   (default 3, 256 x 128)
set -euo pipefail
accumcl="$1"; reps="${2:-3}"; W="${3:-256}"; H="${4:-128}"
mpirun=(mpirun --oversubscribe)
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
cat > "$work/fence.json" <<J
{ "width": $W, "height": $H, "frames": [0, 23], "objects": [ { "type": "fence", "period": 16,
  "duty": 0.5, "motion": { "velocity": [48, 0] } } ] }
J
one_core=(env POCL_MAX_PTHREAD_COUNT=1)
frames=(render "$work/fence.json" --frames 0-23 --samples 64 --spatial-samples 16 --fused --out "$work/f.####.exr")
passes=(render "$work/fence.json" --frames 0 --samples 4096 --spatial-samples 4 --fused --out "$work/p.exr")

# run LABEL CMD...: REPEATS runs; prints "LABEL wall_min wall_median loop_min loop_median"
run() {
  local label="$1"; shift
  local walls=() loops=()
  for ((i = 0; i < reps; i++)); do
    local t0 t1 out
    t0=$(date +%s.%N)
    out="$("$@" 2>/dev/null)"
    t1=$(date +%s.%N)
    walls+=("$(echo "$t1 - $t0" | bc -l)")
    loops+=("$(echo "$out" | sed -n 's/^rendered .* in \([0-9.]*\) s.*/\1/p')")
  done
  local w l
  w=$(printf '%s\n' "${walls[@]}" | sort -g | awk '{a[NR]=$1} END {printf "%.2f %.2f", a[1], a[int((NR+1)/2)]}')
  l=$(printf '%s\n' "${loops[@]}" | sort -g | awk '{a[NR]=$1} END {printf "%.2f %.2f", a[1], a[int((NR+1)/2)]}')
  echo "$label $w $l"
}

report() {  # TITLE then three run lines on stdin
  awk -v title="$1" '
    { label[NR] = $1; wall[NR] = $3; loop[NR] = $5; line[NR] = $0 }
    END {
      print "== " title
      printf "%-26s %9s %9s %9s %9s\n", "", "wall min", "wall med", "loop min", "loop med"
      for (i = 1; i <= NR; i++) { split(line[i], f, " "); printf "%-26s %9s %9s %9s %9s\n", f[1], f[2], f[3], f[4], f[5] }
      s = loop[2] / loop[3]; sw = wall[2] / wall[3]
      printf "speed-up, 2 ranks vs 1 process (1 core each): loop %.2f (efficiency %.0f%%), wall %.2f\n", s, 50 * s, sw
      printf "serial fraction (Karp-Flatt, loop): %.3f\n", (1 / s - 0.5) / 0.5
      printf "2 ranks (1 core each) vs 1 process on both cores: loop %.2f, wall %.2f\n", loop[1] / loop[3], wall[1] / wall[3]
    }'
}

echo "accumcl under MPI, ${W}x${H}, $reps runs each, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
{
  run "1-process,all-cores" "$accumcl" "${frames[@]}"
  run "1-process,1-core" "${one_core[@]}" "$accumcl" "${frames[@]}"
  run "2-ranks,1-core-each" "${mpirun[@]}" -n 2 -x POCL_MAX_PTHREAD_COUNT=1 "$accumcl" "${frames[@]}"
} | report "24 frames, N = 64, 16 spatial samples, --split frames"
{
  run "1-process,all-cores" "$accumcl" "${passes[@]}"
  run "1-process,1-core" "${one_core[@]}" "$accumcl" "${passes[@]}"
  run "2-ranks,1-core-each" "${mpirun[@]}" -n 2 -x POCL_MAX_PTHREAD_COUNT=1 "$accumcl" "${passes[@]}" --split passes
} | report "1 frame, N = 4096, 4 spatial samples, --split passes"
echo "--split passes gathers (R - 1) x $W x $H x 1 channel x 4 bytes (fp32) = (R - 1) x $((W * H * 4)) bytes per frame on rank 0"
