# CAN tests: codec and in-process bus unit tests (label unit), real SocketCAN runs (label vm).
rotrax_add_test(canopen_codec_test SOURCES canopen_codec_test.cpp LIBS rotrax::can)
rotrax_add_test(cia402_test SOURCES cia402_test.cpp LIBS rotrax::can)
rotrax_add_test(candump_log_test SOURCES candump_log_test.cpp LIBS rotrax::can)
rotrax_add_test(candump_ring_test SOURCES candump_ring_test.cpp LIBS rotrax::can rotrax::sim_can_drive rotrax_test_alloc_counter)
rotrax_add_test(bus_load_test SOURCES bus_load_test.cpp LIBS rotrax::can)
rotrax_add_test(raw_profile_test SOURCES raw_profile_test.cpp LIBS rotrax::can)
rotrax_add_test(virtual_bus_test SOURCES virtual_bus_test.cpp LIBS rotrax::can)
rotrax_add_test(socketcan_test SOURCES socketcan_test.cpp LIBS rotrax::can)
rotrax_add_test(can_backend_test SOURCES can_backend_test.cpp LIBS rotrax::can rotrax::sim_can_drive)
rotrax_add_test(can_backend_faults_test SOURCES can_backend_faults_test.cpp LIBS rotrax::can rotrax::sim_can_drive)
rotrax_add_test(can_quick_stop_test SOURCES can_quick_stop_test.cpp LIBS rotrax::can rotrax::sim_can_drive)
rotrax_add_test(can_backend_alloc_test SOURCES can_backend_alloc_test.cpp LIBS rotrax::can rotrax::sim_can_drive rotrax_test_alloc_counter)
rotrax_add_test(can_config_test SOURCES config_test.cpp LIBS rotrax::config rotrax::can)
rotrax_add_test(can_config_validate_test SOURCES config_validate_lines_test.cpp LIBS rotrax::config rotrax::can)
rotrax_add_test(can_loop_test SOURCES loop_can_test.cpp LIBS rotrax::can rotrax::sim_can_drive)

# Without can-utils the vm tests fail with the missing file named (configuring still works).
find_program(ROTRAX_CANSEND cansend)
if(NOT ROTRAX_CANSEND)
  set(ROTRAX_CANSEND /usr/bin/cansend)
endif()
rotrax_add_vm_test(can_vm_loopback SUITE ${CMAKE_CURRENT_SOURCE_DIR}/vm_loopback.sh
  FILES ${ROTRAX_CANSEND} TIMEOUT 120)
# The harness reports a failing suite as a failure (not a pass, not a skip).
rotrax_add_vm_test(can_vm_harness_reports_failure SUITE ${CMAKE_CURRENT_SOURCE_DIR}/vm_failing.sh TIMEOUT 120)
set_tests_properties(can_vm_harness_reports_failure PROPERTIES
  WILL_FAIL FALSE PASS_REGULAR_EXPRESSION "failing on purpose.*vcan_vm: FAIL: suite failed with status 1")

# SocketCan on real vcan: not a unit test (needs vcan); the vm suite runs it.
add_executable(socketcan_vcan_test socketcan_vcan_test.cpp)
target_link_libraries(socketcan_vcan_test PRIVATE rotrax::can GTest::gtest GTest::gtest_main rotrax_warnings)
set_target_properties(socketcan_vcan_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

# rotrax run driving simulated drives over real SocketCAN, candump as the witness (see vm_can_suite.sh).
rotrax_add_vm_test(can_vm_run SUITE ${CMAKE_CURRENT_SOURCE_DIR}/vm_can_suite.sh
  TARGETS rotrax rotrax-sim-drive socketcan_vcan_test
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/vm_run.yaml
  HOST_CHECK /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_vm_run.py $<TARGET_FILE:rotrax>
             ${CMAKE_CURRENT_SOURCE_DIR}/vm_run.yaml
  TIMEOUT 300)

if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_can.cpp)
  target_link_libraries(rotrax_bench PRIVATE rotrax::can rotrax::sim_can_drive)
endif()

# Peers written from the standard in Python (python3-can) over real vcan, in the VM chrooted into
# the host's root (vcan_vm.sh --host-root): bring-up, the controlled stop, the SYNC grid.
rotrax_add_vm_test(can_vm_peer SUITE ${CMAKE_CURRENT_SOURCE_DIR}/vm_peer_suite.sh HOST_ROOT
  TARGETS rotrax
  FILES ${CMAKE_CURRENT_SOURCE_DIR}/vm_peer.yaml ${CMAKE_CURRENT_SOURCE_DIR}/peer_cia402_drive.py
        ${CMAKE_CURRENT_SOURCE_DIR}/peer_sync_listener.py
  HOST_CHECK /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_vm_peer.py
  TIMEOUT 600)

