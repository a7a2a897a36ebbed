#!/usr/bin/env bash
# The two ratios of exact integration's targets, interleaved so that a busy
# moment of a shared machine falls on both sides: for each scene and filter,
# ROUNDS rounds of exact, fused N = 64 and fused at N_FIRST (the smallest N
# whose RMS error against exact is below 1e-4, as bench_exact.sh finds it),
# one after another; the best time of each, and exact's against the others.
#   bench_exact_ratio.sh ACCUMCL [WIDTH HEIGHT [ROUNDS]]   (default 512 x 256, 3)
# N_FIRST per row: fence gaussian 8192, fence box 2048, star gaussian 2048,
# star box 512, wheel gaussian 2048, wheel box 512 (bench_exact.sh at
# 512 x 256; override with FIRST_N="8192 2048 2048 512 2048 512").
set -euo pipefail
accumcl="$1"; W="${2:-512}"; H="${3:-256}"; rounds="${4:-3}"
read -r -a first <<< "${FIRST_N:-8192 2048 2048 512 2048 512}"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/exact_scenes.sh"
write_exact_scenes "$work" "$W" "$H"
seconds() { sed -n 's/.* in \([0-9.]*\) s.*/\1/p'; }
best() { printf "%s\n" "$@" | sort -g | head -1; }
# below the summary's 0.01 s resolution a ratio means nothing
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else printf "n/a" }'; }
printf "%-6s %-14s %9s %9s %14s %12s %14s\n" scene filter exact "N=64" "N_first" "N=64/exact" "N_first/exact"
row=0
for scene in fence star wheel; do
  for filter in gaussian box:width=0.5; do
    nf="${first[$row]}"; row=$((row + 1))
    te=() t64=() tf=()
    for ((i = 0; i < rounds; ++i)); do
      te+=("$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --integrate exact \
               --out "$work/out.exr" | seconds)")
      t64+=("$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --samples 64 \
                --fused --accum fp64 --out "$work/out.exr" | seconds)")
      tf+=("$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --samples "$nf" \
               --fused --accum fp64 --out "$work/out.exr" | seconds)")
    done
    e="$(best "${te[@]}")" s="$(best "${t64[@]}")" f="$(best "${tf[@]}")"
    printf "%-6s %-14s %8ss %8ss %14s %12s %14s\n" "$scene" "$filter" "$e" "$s" "N=$nf ${f}s" \
      "$(ratio "$s" "$e")" "$(ratio "$f" "$e")"
  done
done
