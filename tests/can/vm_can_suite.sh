#!/bin/sh
# vcan integration scenarios (runs under sim/vcan_vm, on vcan0): rotrax run (with --can-log) driving simulated
# CiA 402 drives over real SocketCAN, with candump as the witness. Each scenario leaves its
# artefacts in $ROTRAX_OUT/<scenario>/; check_vm_run.py judges them on the host.
set -u
B=$ROTRAX_BIN
O=$ROTRAX_OUT
for f in rotrax rotrax-sim-drive socketcan_vcan_test candump vm_run.yaml; do
  [ -e "$B/$f" ] || { echo "vm_can_suite: $B/$f missing"; exit 1; }
done
DRIVE_OPTS="--sync-timeout-ms 2000"  # generous: the emulated machine stalls now and then

# scenario DIR CONFIG "DRIVE ARGS|DRIVE ARGS|..."
scenario() {
  dir="$O/$1"
  mkdir -p "$dir"
  cd "$dir" || exit 1
  candump -L vcan0 > candump.log 2> candump.err &
  cd_pid=$!
  pids=""
  old_ifs=$IFS
  IFS='|'
  for d in $3; do
    IFS=$old_ifs
    # shellcheck disable=SC2086
    "$B/rotrax-sim-drive" --iface vcan0 $DRIVE_OPTS $d >> drives.txt 2>&1 &
    pids="$pids $!"
  done
  IFS=$old_ifs
  sleep 0.5
  "$B/rotrax" run "$2" --report run.json --log run.csv --can-log rotrax_can.log > run.txt 2>&1
  echo $? > run.rc
  sleep 0.3
  for p in $pids; do kill "$p" 2>/dev/null; done
  for p in $pids; do wait "$p" 2>/dev/null; done
  kill "$cd_pid"
  wait "$cd_pid" 2>/dev/null
  echo "vm_can_suite: $1: rotrax run exit $(cat run.rc), candump $(wc -l < candump.log) frames"
  cd "$O" || exit 1
}

ip link add dev vcan1 type vcan
ROTRAX_VCAN=vcan0 ROTRAX_VCAN_DOWN=vcan1 "$B/socketcan_vcan_test" > "$O/socketcan_vcan_test.txt" 2>&1
echo $? > "$O/socketcan_vcan_test.rc"
echo "vm_can_suite: socketcan_vcan_test exit $(cat "$O/socketcan_vcan_test.rc")"

sed 's/interface: vcan0/interface: vcan9/' "$B/vm_run.yaml" > "$O/missing_iface.yaml"
sed 's/interface: vcan0/interface: vcan1/' "$B/vm_run.yaml" > "$O/down_iface.yaml"
sed 's/node: 4,/node: 5,/' "$B/vm_run.yaml" > "$O/wrong_node.yaml"

# --position is the motor angle [rad]: motor = sign * (joint - offset) * gear (see vm_run.yaml), so
# pan starts at joint 0.01 rad (motor 0.02) and tilt at joint -0.02 rad (motor 0.12).
scenario run "$B/vm_run.yaml" "--node 3 --position 0.02|--node 4 --position 0.12"
scenario emcy "$B/vm_run.yaml" "--node 3 --position 0.02 --fault emcy@0.5|--node 4 --position 0.12"
scenario wrong_node "$O/wrong_node.yaml" "--node 3"
scenario missing_iface "$O/missing_iface.yaml" ""
scenario down_iface "$O/down_iface.yaml" ""
exit 0
