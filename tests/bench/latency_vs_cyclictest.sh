#!/usr/bin/env bash
# Wake-up latency of the rotrax loop at 1 kHz for N seconds (default 30) on the simulated backend,
# side by side with cyclictest (Debian rt-tests; clock_nanosleep is its default, this version has
# no -n) run at the same time on the same machine.
# Usage: tests/bench/latency_vs_cyclictest.sh BUILD_DIR [SECONDS] [fifo|other]
#   fifo: both with SCHED_FIFO 80 and mlockall (needs the privilege); other: both unprivileged
#   (SCHED_OTHER). Prints p50 / p99 / max [us] for both and the ratios rotrax / cyclictest.
set -euo pipefail
build=${1:?usage: latency_vs_cyclictest.sh BUILD_DIR [SECONDS] [fifo|other]}
seconds=${2:-30}
mode=${3:-other}
command -v cyclictest >/dev/null || { echo "cyclictest missing (Debian package rt-tests)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

rt=false
prio_args=()
if [ "$mode" = fifo ]; then
  rt=true
  prio_args=(-p 80)
fi
cat > "$work/job.yaml" <<YAML
trajectory:
  rate_hz: 1000
  waypoints:
    - {t: 0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}
    - {t: $seconds, euler: {seq: ZYX, angles: [20, 5, 0], degrees: true}}
mount:
  joints:
    - {name: pan, axis: z}
    - {name: tilt, axis: y}
controller:
  path_tolerance: 0      # timing only: a stall must not end the run
  realtime: {enabled: $rt, priority: 80, lock_memory: true}
backend:
  type: sim
YAML

loops=$((seconds * 1000))
cyclictest -m -i 1000 -l "$loops" -q -h 20000 "${prio_args[@]}" > "$work/cyclictest.txt" &
ct=$!
"$build/rotrax" run "$work/job.yaml" --report "$work/report.json" > "$work/rotrax.txt" || true
wait "$ct"

/usr/bin/python3 - "$work/report.json" "$work/cyclictest.txt" "$mode" "$seconds" <<'PY'
import json, sys
report = json.load(open(sys.argv[1]))
lat = report["stats"]["wake_latency_us"]
# cyclictest -h: lines "<us> <count>", then "# Histogram Overflows: <n>" (samples beyond the
# histogram, counted as above it) and "# Max Latencies: <us>"; percentiles by nearest rank.
hist, ct_max, overflows = [], None, 0
for line in open(sys.argv[2]):
    parts = line.split()
    if line.startswith("# Max Latencies"):
        ct_max = float(parts[-1])
    elif line.startswith("# Histogram Overflows"):
        overflows = int(parts[-1])
    elif len(parts) == 2 and not line.startswith("#"):
        hist.append((int(parts[0]), int(parts[1])))
total = sum(c for _, c in hist) + overflows
def pct(p):
    rank, seen = max(1, -(-int(p * total * 1000) // 1000)), 0
    for us, c in hist:
        seen += c
        if seen >= rank:
            return float(us)
    return ct_max
ct = {"p50": pct(0.5), "p99": pct(0.99), "max": ct_max}
print(f"mode {sys.argv[3]}, {sys.argv[4]} s at 1 kHz; rotrax {report['stats']['cycles']} cycles "
      f"(SCHED_FIFO {report['realtime']['sched_fifo']}), cyclictest {total} loops")
print(f"{'':12}{'p50 [us]':>10}{'p99 [us]':>10}{'max [us]':>10}")
print(f"{'rotrax':12}{lat['p50']:10.1f}{lat['p99']:10.1f}{lat['max']:10.1f}")
print(f"{'cyclictest':12}{ct['p50']:10.1f}{ct['p99']:10.1f}{ct['max']:10.1f}")
print(f"{'ratio':12}{lat['p50'] / max(ct['p50'], 1):10.2f}{lat['p99'] / max(ct['p99'], 1):10.2f}"
      f"{lat['max'] / max(ct['max'], 1):10.2f}")
PY
