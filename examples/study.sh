#!/usr/bin/env bash
# The default study, run by `make study`: `accumcl study` with its default
# sweep (6 filters x 2 weightings x 4 point sets x N = 1..256, the T-buffer
# rows, 4 seeds, 3 timing repeats, 1 spatial sample per pixel) on the picket
# fence at 3 slats per frame (its frame 3), the Siemens star and the wagon
# wheel (frame 0 of each), against exact integration; then the accumulation
# formats (fp32, fp16, snorm16) on the wheel up to N = 4096 for the Gaussian
# and the signed Lanczos, grid points. Results, plots and report.md go to
# OUT/<scene>/ and OUT/formats/ (default out/study). Rerunning resumes.
# examples/study_results.py OUT prints the tables of docs/results.md.
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$here/build}"
out="${2:-$here/out/study}"
accumcl="$build/accumcl"
start=$(date +%s)
run() {  # name scene frames [options]
  local name="$1" scene="$2" frames="$3"
  shift 3
  echo "== $name (frames $frames)"
  "$accumcl" study "$here/examples/$scene" --frames "$frames" --out "$out/$name" "$@"
  echo
}
run picket_fence picket_fence.json 3
run star star.json 0
run wagon_wheel wagon_wheel.json 0
run formats wagon_wheel.json 0 --filters gaussian,lanczos --points grid --hardware accum \
    --samples 1,4,16,64,256,1024,4096 --accum fp32,fp16,snorm16 --repeats 1
# Exact integration's own cost beside the fused pass path (1 spatial sample
# per pixel, as in the study): seconds per frame from each command's summary.
echo "== exact integration against the fused path (seconds per frame)"
printf "%-13s %-30s %9s %9s %9s\n" scene filter exact "N=64" "N=4096"
secs() { sed -n 's/.* in \([0-9.]*\) s.*/\1/p'; }
for spec in "picket_fence 3" "star 0" "wagon_wheel 0"; do
  set -- $spec
  for filter in gaussian box:width=0.5; do
    common=("$here/examples/$1.json" --frames "$2" --filter "$filter" --spatial-samples 1 --out "$out/timing.exr")
    e="$("$accumcl" render "${common[@]}" --integrate exact | secs)"
    f64="$("$accumcl" render "${common[@]}" --fused --samples 64 | secs)"
    f4k="$("$accumcl" render "${common[@]}" --fused --samples 4096 | secs)"
    printf "%-13s %-30s %9s %9s %9s\n" "$1" "$filter" "$e" "$f64" "$f4k"
  done
done
rm -f "$out/timing.exr"
echo
echo "study done in $(( $(date +%s) - start )) s: $out/*/report.md"
