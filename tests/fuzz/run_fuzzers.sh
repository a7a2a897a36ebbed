#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz/ for SECONDS each; fails on the
# first finding (a crash, a sanitizer report, a leak, an uncaught exception,
# a FUZZ_CHECK, an input slower than 10 s). `make fuzz` calls it:
#   tests/fuzz/run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]
# Seeds: tests/fuzz/corpus/<target>/ (read only). What a run finds that is
# new goes to BUILD_DIR/fuzz/corpus/<target>/; a crashing input to
# BUILD_DIR/fuzz/artifacts/<target>-crash-<sha1>, printed at the end.
set -euo pipefail
src="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:?usage: run_fuzzers.sh BUILD_DIR SECONDS [TARGET...]}" && pwd)"
seconds="${2:-30}"
shift 2 || shift $#
if [ $# -gt 0 ]; then
  targets=("$@")
else
  targets=()
  for f in "$src"/fuzz_*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi

# Leaks inside OpenImageIO (the scene target reads a small image) are
# suppressed as in the ASan suite; see tests/sanitizers/lsan.supp.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$src/../sanitizers/lsan.supp:print_suppressions=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"

failed=()
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/$t"
  [ -x "$exe" ] || { echo "run_fuzzers.sh: $exe not built" >&2; exit 2; }
  seeds="$src/corpus/${t#fuzz_}"
  [ -d "$seeds" ] || { echo "run_fuzzers.sh: no seed corpus $seeds" >&2; exit 2; }
  corpus="$build/fuzz/corpus/$t"
  artifacts="$build/fuzz/artifacts"
  mkdir -p "$corpus" "$artifacts"
  dict=()
  [ -f "$src/${t#fuzz_}.dict" ] && dict=(-dict="$src/${t#fuzz_}.dict")
  echo "== $t: ${seconds} s"
  log="$build/fuzz/$t.log"
  if "$exe" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$artifacts/$t-" "${dict[@]}" "$corpus" "$seeds" >"$log" 2>&1; then
    grep -E '^stat::number_of_executed_units|^#[0-9]+ *DONE' "$log" | tail -2 || true
  else
    echo "FAILED: $t (log: $log)"
    grep -E 'ERROR|FUZZ_CHECK|runtime error|Test unit written|uncaught|deadly' "$log" | head -20 || true
    failed+=("$t")
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "run_fuzzers.sh: findings in: ${failed[*]}; inputs in $build/fuzz/artifacts/" >&2
  echo "  reproduce: $build/tests/fuzz/<target> <input file>" >&2
  exit 1
fi
echo "run_fuzzers.sh: no findings (${#targets[@]} targets, ${seconds} s each)"
