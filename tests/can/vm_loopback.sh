#!/bin/sh
# vcan smoke test (runs under sim/vcan_vm): 20 frames sent with cansend arrive in candump's log.
candump -L vcan0 > "$ROTRAX_OUT/loopback.log" &
pid=$!
sleep 0.2
i=0
while [ $i -lt 20 ]; do cansend vcan0 "123#$(printf '%08X' $i)"; i=$((i + 1)); done
sleep 0.2
kill $pid
n=$(grep -c ' vcan0 123#' "$ROTRAX_OUT/loopback.log")
echo "vm_loopback: candump saw $n of 20 frames"
[ "$n" -eq 20 ] && grep -q "123#00000013" "$ROTRAX_OUT/loopback.log"
