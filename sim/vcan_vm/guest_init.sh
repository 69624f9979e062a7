#!/bin/busybox sh
# /init of the vcan test VM: loads the CAN modules, creates vcan0, runs /suite.sh, sends the
# artefacts in /out to the host on ttyS1 (tar | base64) and reports through isa-debug-exit.
/bin/busybox --install -s /bin
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
mount -t tmpfs tmp /tmp

report() {  # $1 = pass|fail
  echo "ROTRAX-VM-RESULT $1"
  stty -F /dev/ttyS1 raw -echo 2>/dev/null
  (cd /out && tar -c . | base64) > /dev/ttyS1
  if [ "$1" = pass ]; then code='\000'; else code='\001'; fi
  printf "$code" | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
  poweroff -f
}

for m in can can-raw can-dev vcan; do
  insmod /lib/modules/$m.ko || { echo "vcan_vm guest: insmod $m failed"; report fail; }
done
ip link add dev vcan0 type vcan && ip link set vcan0 up ||
  { echo "vcan_vm guest: cannot create vcan0"; report fail; }

export ROTRAX_BIN=/opt/rotrax ROTRAX_OUT=/out PATH=/opt/rotrax:/bin
cd /tmp
if sh /suite.sh; then report pass; else echo "vcan_vm guest: suite status $?"; report fail; fi
