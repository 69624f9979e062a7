add_subdirectory(backend)        # rotrax::sim: servo model + simulated backend (fault injection)
if(ROTRAX_WITH_CAN)
  add_subdirectory(can_drive)    # simulated CiA 402 drive, rotrax-sim-drive
  add_subdirectory(vcan_vm)      # qemu harness for vcan where the kernel has none
endif()
if(ROTRAX_WITH_MODBUS)
  add_subdirectory(modbus_gimbal)  # simulated Modbus gimbal, rotrax-sim-modbus
endif()
add_subdirectory(target)         # rotrax-sim-target: a subject on a figure of eight, as a UDP target stream
