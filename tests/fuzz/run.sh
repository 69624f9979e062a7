#!/usr/bin/env bash
# Runs every libFuzzer target for SECONDS each, nice'd, ROTRAX_FUZZ_JOBS at a time (default: the
# number of CPUs; each libFuzzer process is single-threaded), from the seeds in
# tests/fuzz/corpus/<target> with its dictionary when there is one:
#   tests/fuzz/run.sh SECONDS [BUILD_DIR] [TARGET...]
# BUILD_DIR (default build-fuzz) is configured with clang and -DROTRAX_FUZZ=ON:
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14 -DROTRAX_FUZZ=ON \
#         -DROTRAX_BUILD_TESTS=OFF -DROTRAX_BUILD_BENCHMARKS=OFF && cmake --build build-fuzz --target rotrax_fuzz
# The growing corpus is kept in BUILD_DIR/fuzz-corpus/<target>; a crash, a leak or a hang (no
# answer within 10 s for one input) leaves its input in BUILD_DIR/fuzz-artifacts/ and makes the
# script exit 1. Each target's last status line (executions, coverage) is printed.
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
seconds=${1:?usage: run.sh SECONDS [BUILD_DIR] [TARGET...]}
build=${2:-build-fuzz}
shift $(( $# >= 2 ? 2 : 1 ))
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for t in "$build"/fuzz/fuzz_*; do [ -x "$t" ] && targets+=("$(basename "$t")"); done
fi
[ ${#targets[@]} -gt 0 ] || { echo "run.sh: no fuzz targets in $build/fuzz (build the rotrax_fuzz target)" >&2; exit 2; }
mkdir -p "$build/fuzz-artifacts"
parallel=${ROTRAX_FUZZ_JOBS:-$(nproc)}
[[ $parallel =~ ^[1-9][0-9]*$ ]] || { echo "run.sh: ROTRAX_FUZZ_JOBS must be a positive integer, got '$parallel'" >&2; exit 2; }
# One target: its log, and its exit status in <log>.status (read after all have ended).
run_one() {
  local t=$1 corpus="$build/fuzz-corpus/$1" log="$build/fuzz-artifacts/$1.log"
  mkdir -p "$corpus"
  local args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
              -artifact_prefix="$build/fuzz-artifacts/$t-")
  [ -f "$here/dict/$t.dict" ] && args+=(-dict="$here/dict/$t.dict")
  local seeds=()
  [ -d "$here/corpus/$t" ] && seeds+=("$here/corpus/$t")
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
    nice -n 10 "$build/fuzz/$t" "${args[@]}" "$corpus" "${seeds[@]}" >"$log" 2>&1
  echo $? >"$log.status"
}
echo "== ${#targets[@]} targets, $seconds s each, $parallel at a time"
for t in "${targets[@]}"; do
  rm -f "$build/fuzz-artifacts/$t.log.status"
  while [ "$(jobs -rp | wc -l)" -ge "$parallel" ]; do wait -n; done
  run_one "$t" &
done
wait
failed=0
for t in "${targets[@]}"; do
  log="$build/fuzz-artifacts/$t.log"
  echo "== $t: $seconds s"
  if [ "$(cat "$log.status" 2>/dev/null)" = 0 ]; then
    grep -E '^#[0-9]+.*(DONE|pulse)' "$log" | tail -1
    grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$log" | tr '\n' ' '; echo
  else
    echo "run.sh: $t FAILED (log: $log):" >&2
    grep -E 'ERROR|SUMMARY|Test unit written|timeout' "$log" | head -8 >&2
    failed=1
  fi
done
exit $failed
