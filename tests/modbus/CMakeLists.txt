# Modbus: codec units, the backend against the simulated gimbal (TCP loopback, RTU over a pty),
# the control loop over Modbus, and peers written by others (pymodbus, label `peer`).
rotrax_add_test(rotrax_modbus_register_map_test SOURCES register_map_test.cpp LIBS rotrax::modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_errors_test SOURCES errors_test.cpp LIBS rotrax::modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_backend_tcp_test SOURCES backend_tcp_test.cpp LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_backend_rtu_test SOURCES backend_rtu_test.cpp LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_config_test SOURCES config_test.cpp LIBS rotrax::config rotrax::modbus)
rotrax_add_test(rotrax_modbus_loop_test SOURCES loop_modbus_test.cpp LIBS rotrax::modbus rotrax::sim_modbus)

# Peers written by others (Debian python3-pymodbus): label `peer`.
execute_process(COMMAND /usr/bin/python3 -c "import pymodbus, serial" RESULT_VARIABLE ROTRAX_NO_PYMODBUS OUTPUT_QUIET ERROR_QUIET)
if(ROTRAX_NO_PYMODBUS)
  message(STATUS "rotrax: /usr/bin/python3 lacks pymodbus or pyserial: Modbus peer tests skipped (apt-get install python3-pymodbus)")
else()
  add_executable(rotrax_modbus_peer_server_test peer_pymodbus_server_test.cpp)
  target_link_libraries(rotrax_modbus_peer_server_test PRIVATE rotrax::modbus GTest::gtest GTest::gtest_main rotrax_warnings)
  target_compile_definitions(rotrax_modbus_peer_server_test PRIVATE
    ROTRAX_BINARY_DIR="${PROJECT_BINARY_DIR}" ROTRAX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(rotrax_modbus_peer_server_test PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  add_dependencies(rotrax_modbus_peer_server_test rotrax)
  gtest_discover_tests(rotrax_modbus_peer_server_test DISCOVERY_TIMEOUT 60 PROPERTIES LABELS peer)
  add_test(NAME rotrax_modbus_peer_pymodbus_client
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/peer_pymodbus_client.py --sim $<TARGET_FILE:rotrax-sim-modbus>)
  set_tests_properties(rotrax_modbus_peer_pymodbus_client PROPERTIES LABELS peer TIMEOUT 120)
endif()

# Full `rotrax run`s against rotrax-sim-modbus (both programs from this build tree).
rotrax_add_test(rotrax_modbus_run_test SOURCES run_test.cpp LIBS PkgConfig::LIBMODBUS)
add_dependencies(rotrax_modbus_run_test rotrax rotrax-sim-modbus)

if(TARGET rotrax_bench)
  target_sources(rotrax_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/bench/bench_modbus.cpp)
  target_link_libraries(rotrax_bench PRIVATE rotrax::modbus rotrax::sim_modbus)
endif()
rotrax_add_test(rotrax_modbus_alloc_test SOURCES backend_alloc_test.cpp LIBS rotrax::modbus rotrax::sim_modbus
                rotrax_test_alloc_counter)
rotrax_add_test(rotrax_modbus_backend_reconnect_test SOURCES backend_reconnect_test.cpp LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
