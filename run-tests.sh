#!/usr/bin/env bash
# Quick start 2/2: install what is missing (Debian packages), build, and run the whole test suite:
#   1. Release build, every test (unit, integration, the python peers, the vcan suite in a VM);
#   2. the same tests once more under AddressSanitizer + UndefinedBehaviorSanitizer (any report
#      fails the run), except the VM, python-peer and package-export suites (same code paths, or not sanitizable);
#   3. ThreadSanitizer on the threaded parts only (loop, log ring, progress thread and signals of
#      `rotrax run`, CAN and Modbus backends): a few test targets, not the whole tree;
#   4. every libFuzzer target for 30 s (clang-14; only the fuzz targets and their libraries);
#   5. a 60 s soak (sim at 1 kHz, Modbus TCP against rotrax-sim-modbus): memory, descriptors, overruns.
# Added CI time, measured on a 2-core machine: see the README's "Tests" section.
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
# The sanitizer builds (ASan, TSan) and the fuzz build use -O1 -g1 (line tables: stack traces keep file and line): about
# 40 % less compile time than RelWithDebInfo's -O2 -g on this code (measured on src/plan/time_warp.cpp
# under ASan: 20 s -> 12 s), the usual level for sanitizers and libFuzzer.
san_flags=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")
cmake -S . -B build-asan -G Ninja "${san_flags[@]}" -DROTRAX_SANITIZE=ON \
      -DROTRAX_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-asan -j "$jobs"
echo "== sanitizer tests"
ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:abort_on_error=0 \
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900 -LE 'vm|peer|package'

echo "== ThreadSanitizer build (loop, log ring, progress thread, signals, CAN and Modbus backends)"
tsan_tests=(rotrax_control_loop_test rotrax_control_log_ring_test rotrax_integration_real_clock_test
            rotrax_app_run_cli_test can_backend_test can_loop_test rotrax_modbus_backend_tcp_test rotrax_modbus_loop_test)
cmake -S . -B build-tsan -G Ninja "${san_flags[@]}" -DROTRAX_SANITIZE=thread \
      -DROTRAX_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-tsan -j "$jobs" --target "${tsan_tests[@]}" rotrax rotrax-sim-modbus rotrax-sim-drive
echo "== ThreadSanitizer tests"
for t in "${tsan_tests[@]}"; do
  TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 build-tsan/tests/"$t" --gtest_brief=1
done

echo "== fuzz build (clang-14, libFuzzer + ASan + UBSan)"
cmake -S . -B build-fuzz -G Ninja "${san_flags[@]}" -DCMAKE_CXX_COMPILER=clang++-14 \
      -DROTRAX_FUZZ=ON -DROTRAX_BUILD_TESTS=OFF -DROTRAX_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build build-fuzz -j "$jobs" --target rotrax_fuzz
echo "== fuzz: 30 s per target"
tests/fuzz/run.sh 30 build-fuzz

echo "== soak: 60 s"
tests/soak/soak.sh 60 build

echo "== all tests passed in $(( $(date +%s) - start )) s"
