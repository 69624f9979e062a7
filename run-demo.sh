#!/usr/bin/env bash
# Quick start 1/2: install what is missing (Debian packages), build rotrax, and run the default
# demo: a camera pan-tilt head following orientation waypoints on the simulated backend.
# Extra arguments go to `rotrax run` (e.g. --report run.json --log run.csv).
set -euo pipefail
cd "$(dirname "$0")"
bash .ci/deps.sh build
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target rotrax
exec build/rotrax run config/gimbal_pan_tilt.yaml "$@"
