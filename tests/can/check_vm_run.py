#!/usr/bin/python3
"""Judges the artefacts of vm_can_suite.sh.
usage: check_vm_run.py ROTRAX VM_RUN.yaml OUT
candump's log (OUT/*/candump.log) is the independent witness: it is parsed with python-can and
checked for the NMT and enable sequence, the SYNC period, the RPDO targets against the plan
(sampled on the host by `ROTRAX plan VM_RUN.yaml`, scaled to counts here) and that no drive is
left enabled. Prints every failed check and exits 1 if there is one."""
import csv
import json
import math
import statistics
import subprocess
import sys
from collections import Counter
from pathlib import Path

import can

ROTRAX, CONFIG, OUT = sys.argv[1], sys.argv[2], Path(sys.argv[3])
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
    return ok


def frames(path):
    """(time [s], id, data bytes) of every frame in a candump -L log, read by python-can."""
    return [(m.timestamp, m.arbitration_id, bytes(m.data)) for m in can.CanutilsLogReader(str(path))]


def u16(d, at):
    return d[at] | d[at + 1] << 8


def i32(d, at):
    v = d[at] | d[at + 1] << 8 | d[at + 2] << 16 | d[at + 3] << 24
    return v - (1 << 32) if v & 0x80000000 else v


# The joints of vm_run.yaml: node, counts per joint radian, sign, offset.
JOINTS = {"pan": (3, 4096 * 2.0 / (2 * math.pi), 1, 0.0), "tilt": (4, 8192 / (2 * math.pi), -1, 0.1)}


def counts(q, joint):
    _, k, sign, offset = JOINTS[joint]
    return int(math.floor(sign * (q - offset) * k + 0.5))


def rc(name):
    return int((OUT / name / "run.rc").read_text().strip())


def text(name):
    return (OUT / name / "run.txt").read_text()


def controlwords(log, node):
    return [u16(d, 0) for _, i, d in log if i == 0x200 + node and len(d) == 6]


def last_state_disabled(log, node):
    sw = [u16(d, 0) for _, i, d in log if i == 0x180 + node and len(d) == 6]
    return bool(sw) and (sw[-1] & 0x6F) != 0x27 and (sw[-1] & 0x6F) != 0x23


def in_order(seq, wanted):
    it = iter(seq)
    return all(any(x == w for x in it) for w in wanted)


# ---- SocketCan on real vcan (a GoogleTest binary run inside) ----
gt = (OUT / "socketcan_vcan_test.txt").read_text()
if not check(int((OUT / "socketcan_vcan_test.rc").read_text()) == 0 and "[  PASSED  ] 8 tests." in gt,
             "socketcan_vcan_test: all 8 tests passed on vcan0"):
    print("\n".join(line for line in gt.splitlines() if "Failure" in line or "FAILED" in line or "Which is" in line
                     or "Expected" in line or "Value of" in line or "Actual" in line))

# ---- the normal run ----
run = OUT / "run"
report = json.loads((run / "run.json").read_text())
check(rc("run") == 0, f"run: rotrax run exit 0 (got {rc('run')}: {report.get('message')})")
check(report["outcome"] == "completed", f"run: outcome completed (got {report['outcome']})")
log = frames(run / "candump.log")
own = frames(run / "rotrax_can.log")
check(len(log) > 1000, f"run: candump captured {len(log)} frames")
nmt = [d for _, i, d in log if i == 0x000]
check(nmt[:2] == [b"\x81\x03", b"\x81\x04"], f"run: NMT reset node 3, 4 first (got {[x.hex() for x in nmt[:2]]})")
check(b"\x01\x03" in nmt and b"\x01\x04" in nmt, "run: NMT start for nodes 3 and 4")
check(nmt[-2:] == [b"\x80\x03", b"\x80\x04"], f"run: NMT pre-operational last (got {[x.hex() for x in nmt[-2:]]})")
for node in (3, 4):
    reset = next(k for k, (_, i, d) in enumerate(log) if i == 0 and d == bytes([0x81, node]))
    boot = [k for k, (_, i, d) in enumerate(log) if i == 0x700 + node and d == b"\x00" and k > reset]
    check(len(boot) == 1, f"run: node {node} sent one boot-up after its NMT reset")
    sdo = [d for _, i, d in log if i == 0x600 + node]
    check(bytes.fromhex("2f60600008000000") in sdo, f"run: node {node}: SDO write 0x6060 = 8 (CSP)")
    check(bytes.fromhex("2b17100032000000") in sdo, f"run: node {node}: SDO write 0x1017 = 50 ms")
    check(bytes.fromhex("2fc2600101000000") in sdo and bytes.fromhex("2fc26002fd000000") in sdo,
          f"run: node {node}: SDO write 0x60C2 = 1 x 10^-3 s")
    cws = controlwords(log, node)
    check(in_order(cws, [0x0006, 0x0007, 0x000F, 0x0002, 0x0000]),
          f"run: node {node}: controlwords shutdown, switch on, enable, quick stop, disable in order")
    check(cws and cws[-1] == 0x0000, f"run: node {node}: last controlword is disable voltage")
    check(last_state_disabled(log, node), f"run: node {node}: not enabled at the end (last statusword)")
pan_limits = [d for _, i, d in log if i == 0x603 and d[:4] == bytes.fromhex("23 7d 60 01")]
check(len(pan_limits) == 1 and i32(pan_limits[0], 4) == counts(-2.9, "pan"),
      "run: node 3: software limit 0x607D:01 = -2.9 rad in counts")

# RPDO targets = the plan after scaling, cycle for cycle. The plan is sampled on the host at the
# control rate; the run's CSV says which plan time each cycle streamed: row k holds the command
# due at its cycle, written in the cycle of row k - 1 (RPDOs, then SYNC), and the last row's cycle
# writes nothing. The loop skips ticks after an overrun, so the CSV's cycle numbers say which 1 ms
# tick each write belongs to.
plan = list(csv.DictReader(subprocess.run([ROTRAX, "plan", CONFIG], check=True, capture_output=True,
                                          text=True).stdout.splitlines()))
rows = list(csv.DictReader((run / "run.csv").open()))
period = 1.0 / report["rate_hz"]


def planned(joint, t):
    k = min(int(round(float(t) / period)), len(plan) - 1)
    return float(plan[k][joint + "_pos"])


for joint, (node, _, _, _) in JOINTS.items():
    cycles = []  # (target sent to this node in the cycle, its controlword, SYNC time)
    last = None
    for t, i, d in log:
        if i == 0x200 + node and len(d) == 6:
            last = (i32(d, 2), u16(d, 0))
        elif i == 0x080 and last is not None:
            cycles.append((last[0], last[1], t))
            last = None
    stream = [(target, t) for target, cw, t in cycles if cw == 0x000F]
    expected = [counts(planned(joint, r["t"]), joint) for r in rows[1:]]
    n = len(expected)
    offsets = [o for o in range(len(stream) - n + 1) if [x for x, _ in stream[o:o + n]] == expected]
    if not check(n >= 100 and len(offsets) > 0,
                 f"run: {joint}: all {n} RPDO1 targets of the run equal the plan after scaling"):
        continue
    o = offsets[-1]
    sync_t = [t for _, t in stream[o:o + n]]
    tick = [int(r["cycle"]) for r in rows[:-1]]
    # The SYNC of the write in cycle c goes out at t0 + c * period + (wake-up and compute delay
    # >= 0). The on-time cycles form the lower envelope: flat if SYNC runs on the 1 ms grid, with a
    # slope if it ran at another period. Compare the envelope in the first and last quarter.
    late = [sync_t[j] - tick[j] * period for j in range(n)]
    q = max(n // 4, 1)
    drift = min(late[-q:]) - min(late[:q])
    span = (tick[-1] - tick[0]) * period
    # 5 ms over ~2 s: a period off by 0.25 % would fail; stalls of the emulator do not.
    check(abs(drift) < 5e-3, f"run: {joint}: SYNC on the {period * 1e3:g} ms grid over {span:.2f} s "
          f"(envelope drift {drift * 1e3:+.3f} ms, i.e. period off by {drift / span * 1e6:+.0f} ppm)")
    base = min(late)
    print(f"info run: {joint}: SYNC lateness behind the grid: median {(statistics.median(late) - base) * 1e3:.3f} ms, "
          f"max {(max(late) - base) * 1e3:.3f} ms")
syncs = [t for t, i, d in log if i == 0x080]
check(len(syncs) >= report["stats"]["cycles"] - 1, f"run: {len(syncs)} SYNCs for {report['stats']['cycles']} cycles")
print(f"info run: 1 kHz loop inside the VM: {report['stats']['cycles']} cycles, "
      f"{report['stats']['overruns']} overruns, {report['stats']['skipped_ticks']} skipped ticks")

# Our own log is a subset of what the witness saw.
missing = Counter((i, d) for _, i, d in own) - Counter((i, d) for _, i, d in log)
check(len(own) > 1000 and not missing, f"run: all {len(own)} frames of rotrax's --can-log are in candump's log")

# ---- an EMCY mid-run ----
emcy = json.loads((OUT / "emcy" / "run.json").read_text())
check(rc("emcy") == 1, f"emcy: rotrax run exit 1 (got {rc('emcy')})")
check("EMCY 0x2310" in emcy["message"], f"emcy: the report names the EMCY: {emcy['message']}")
elog = frames(OUT / "emcy" / "candump.log")
check(any(i == 0x083 and d[:2] == b"\x10\x23" for _, i, d in elog), "emcy: candump saw EMCY 0x2310 from node 3")
for node in (3, 4):
    check(controlwords(elog, node)[-1:] == [0x0000], f"emcy: node {node}: last controlword is disable voltage")
    check(last_state_disabled(elog, node), f"emcy: node {node}: not enabled at the end")

# ---- bad configurations ----
wn = json.loads((OUT / "wrong_node" / "run.json").read_text())
check(rc("wrong_node") == 1 and "node 5 sent no boot-up" in wn["message"] and "nodes heard on the bus: 3" in wn["message"],
      f"wrong_node: activation fails naming node 5 and the node heard: {wn['message']}")
wlog = frames(OUT / "wrong_node" / "candump.log")
check(not any(i == 0x183 for _, i, d in wlog), "wrong_node: node 3 was never started (no TPDO)")
check(rc("missing_iface") == 2 and "'vcan9' does not exist" in text("missing_iface"),
      f"missing_iface: exit 2 naming vcan9: {text('missing_iface').strip()}")
check(rc("down_iface") == 2 and "'vcan1' is down" in text("down_iface"),
      f"down_iface: exit 2 saying vcan1 is down: {text('down_iface').strip()}")

print(f"check_vm_run: {len(failures)} failed check(s)")
sys.exit(1 if failures else 0)
