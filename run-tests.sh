#!/usr/bin/env bash
# Quick start 2/2: install what is missing (Debian packages), build, and run the whole test suite:
#   1. Release build, every test (unit, integration, the python peers, the vcan suite in a VM);
#   2. the same tests once more under AddressSanitizer + UndefinedBehaviorSanitizer (any report
#      fails the run), except the VM, python-peer and package-export suites (same code paths, or not sanitizable).
set -euo pipefail
cd "$(dirname "$0")"
jobs=$(nproc)
start=$(date +%s)
bash .ci/deps.sh test

echo "== release build"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$jobs"
echo "== release tests"
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 900

echo "== sanitizer build (ASan + UBSan)"
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DROTRAX_SANITIZE=ON \
      -DROTRAX_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j "$jobs"
echo "== sanitizer tests"
ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0 \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900 -LE 'vm|peer|package'

echo "== all tests passed in $(( $(date +%s) - start )) s"
