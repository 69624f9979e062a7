#!/bin/sh
# A suite that fails on purpose (status 3 after using vcan0): the harness must report it as a
# failure, so that ctest sees a red test (the test is registered with WILL_FAIL).
ip link show vcan0 > "$ROTRAX_OUT/link.txt" || exit 1
echo "vm_failing: failing on purpose"
exit 3
