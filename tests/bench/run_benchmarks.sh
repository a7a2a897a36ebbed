#!/bin/sh
# Runs every Google Benchmark program of a build: ./tests/bench/run_benchmarks.sh [BUILD_DIR]
# Each program's results go to BUILD_DIR/bench-results/<name>.json as well as stdout.
# Extra arguments after the build dir are passed to every program
# (e.g. --benchmark_filter=fp32 --benchmark_repetitions=5).
set -eu
build=${1:-build}
[ $# -gt 0 ] && shift
dir="$build/tests/bench"
out="$build/bench-results"
mkdir -p "$out"
found=0
for prog in "$dir"/bench_*; do
  [ -f "$prog" ] && [ -x "$prog" ] || continue
  found=1
  name=$(basename "$prog")
  echo "== $name"
  "$prog" --benchmark_out="$out/$name.json" --benchmark_out_format=json "$@"
done
if [ "$found" -eq 0 ]; then
  echo "run_benchmarks.sh: no bench_* programs in $dir (build them first: cmake --build $build)" >&2
  exit 1
fi
