# CAN tests: codec and in-process bus unit tests (label unit), real SocketCAN runs (label vm).
rotrax_add_test(can_backend_test SOURCES can_backend_test.cpp LIBS rotrax::can rotrax::sim_can_drive)

find_program(ROTRAX_CANSEND cansend REQUIRED)
rotrax_add_vm_test(can_vm_loopback SUITE ${CMAKE_CURRENT_SOURCE_DIR}/vm_loopback.sh
  FILES ${ROTRAX_CANSEND} TIMEOUT 120)
