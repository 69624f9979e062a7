# vcan_vm
