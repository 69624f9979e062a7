#!/usr/bin/env bash
# Builds and runs the outside project of tests/package one of two ways:
#   check.sh install BUILD SRC SCRATCH  installs BUILD into a scratch prefix, find_package(rotrax COMPONENTS ...)
#   check.sh subdir  BUILD SRC SCRATCH  add_subdirectory(SRC): rotrax must not touch the parent's build
#                                       type, warnings, tests or benchmarks (embedded_checks.cmake and below)
set -euo pipefail
mode=$1; build=$2; src=$3; scratch=$4
rm -rf "$scratch"; mkdir -p "$scratch"
launcher=$(sed -n 's/^CMAKE_CXX_COMPILER_LAUNCHER:[A-Z]*=//p' "$build/CMakeCache.txt")
cxx=$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt")
common=(-G Ninja -DCMAKE_CXX_COMPILER="$cxx" ${launcher:+-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"})
case $mode in
  install)
    cmake --install "$build" --prefix "$scratch/prefix" >/dev/null
    cmake -S "$src/tests/package" -B "$scratch/consumer" "${common[@]}" -DCMAKE_PREFIX_PATH="$scratch/prefix" >/dev/null
    cmake --build "$scratch/consumer" >/dev/null
    "$scratch/consumer/drivers"
    # A component the package does not have is not found (the check above could fail).
    mkdir -p "$scratch/missing"
    printf 'cmake_minimum_required(VERSION 3.25)\nproject(m LANGUAGES CXX)\nfind_package(rotrax REQUIRED COMPONENTS core nosuch)\n' \
      >"$scratch/missing/CMakeLists.txt"
    if cmake -S "$scratch/missing" -B "$scratch/missing/build" "${common[@]}" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
         >"$scratch/missing.log" 2>&1; then
      echo "find_package(rotrax COMPONENTS nosuch) succeeded"; exit 1
    fi
    ;;
  subdir)
    # No build type on purpose: rotrax must not set one (embedded_checks.cmake fails the configure).
    cmake -S "$src/tests/package" -B "$scratch/consumer" "${common[@]}" -DROTRAX_SOURCE_DIR="$src" >/dev/null
    cmake --build "$scratch/consumer" --target consumer >/dev/null
    commands=$(ninja -C "$scratch/consumer" -t commands consumer)
    own=$(grep -F -- "$src/tests/package/main.cpp" <<<"$commands")
    theirs=$(grep -F -- "$src/src/math/rotation.cpp" <<<"$commands")
    # rotrax's own targets carry its warnings (so the grep below can see them) ...
    grep -q -- ' -Wall ' <<<"$theirs" || { echo "rotrax's warnings missing on its own target: $theirs"; exit 1; }
    # ... the parent's target neither them nor an optimisation level rotrax chose.
    if grep -E -q -- ' -W[a-z]| -O[0-9s]' <<<"$own"; then echo "the parent's target got rotrax's flags: $own"; exit 1; fi
    ;;
  *) echo "usage: check.sh install|subdir BUILD SRC SCRATCH" >&2; exit 2 ;;
esac
"$scratch/consumer/consumer"
