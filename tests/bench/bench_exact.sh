#!/usr/bin/env bash
# Exact integration against the fused pass path, same run, same machine:
# time per frame and RMS error against the exact render, for the fence
# (3 slats per frame), the star and the wagon wheel, Gaussian (sigma 0.5) and
# box:width=0.5, 16 spatial samples; past N = 4096 only where the error is
# still above 1e-4, and at half the first N below 1e-4. The last lines:
# exact against N = 64, and the smallest N tried below 1e-4 against exact.
#   bench_exact.sh ACCUMCL [WIDTH HEIGHT]     (default 256 x 128)
set -euo pipefail
accumcl="$1"; W="${2:-256}"; H="${3:-128}"
work="$(mktemp -d)"; trap 'rm -rf "$work"' EXIT
. "$(dirname "$0")/exact_scenes.sh"
write_exact_scenes "$work" "$W" "$H"
seconds() { sed -n 's/.* in \([0-9.]*\) s.*/\1/p'; }
# oiiotool --diff exits non-zero when the images differ: only its figure counts.
rms() { { oiiotool "$1" "$2" --diff 2>&1 || true; } | sed -n 's/.*RMS error = \([0-9.e+-]*\).*/\1/p'; }
below() { awk -v a="$1" 'BEGIN { exit !(a < 1e-4) }'; }
# below the summary's 0.01 s resolution a ratio means nothing
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (b > 0) printf "%.2f", a / b; else printf "n/a" }'; }
printf "%-6s %-14s %-12s %9s %12s %s\n" scene filter path seconds "rms vs exact" "events/sample"
summary=()
for scene in fence star wheel; do
  for filter in gaussian box:width=0.5; do
    tag="$scene.${filter%%:*}"
    line="$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --integrate exact \
            --out "$work/$tag.exact.exr")"
    ev="$(echo "$line" | sed -n 's/.*exact, \([0-9.]*\) events per sample on average, \([0-9]*\) at most.*/\1 (max \2)/p')"
    te="$(echo "$line" | seconds)"
    printf "%-6s %-14s %-12s %9s %12s %s\n" "$scene" "$filter" exact "$te" 0 "$ev"
    t64="" first=""
    # Past N = 4096 only while the error is still above 1e-4: the smallest N below it.
    for n in 16 64 256 1024 4096 16384; do
      if [ "$n" = 16384 ] && [ -n "$first" ]; then break; fi
      line="$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --samples "$n" \
              --fused --accum fp64 --out "$work/$tag.$n.exr")"
      t="$(echo "$line" | seconds)"
      e="$(rms "$work/$tag.$n.exr" "$work/$tag.exact.exr")"
      printf "%-6s %-14s %-12s %9s %12s\n" "$scene" "$filter" "fused N=$n" "$t" "$e"
      [ "$n" = 64 ] && t64="$t"
      if [ -z "$first" ] && below "$e"; then first="N=$n in $t s, $(ratio "$t" "$te")x exact's time"; nf=$n; fi
    done
    # The sweep steps by 4: half the first N below 1e-4 may be below it too.
    if [ -n "$first" ] && [ "$nf" -gt 16 ]; then
      n=$((nf / 2))
      line="$("$accumcl" render "$work/$scene.json" --frames 0 --filter "$filter" --samples "$n" \
              --fused --accum fp64 --out "$work/$tag.$n.exr")"
      t="$(echo "$line" | seconds)"
      e="$(rms "$work/$tag.$n.exr" "$work/$tag.exact.exr")"
      printf "%-6s %-14s %-12s %9s %12s\n" "$scene" "$filter" "fused N=$n" "$t" "$e"
      if below "$e"; then first="N=$n in $t s, $(ratio "$t" "$te")x exact's time"; fi
    fi
    summary+=("$scene $filter: exact $te s, fused N=64 $t64 s (exact / N=64 = $(ratio "$te" "$t64")); smallest N below 1e-4: ${first:-none up to 16384}")
  done
done
printf "%s\n" "${summary[@]}"
