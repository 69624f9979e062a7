# The simulators (sim/): the servo model and simulated backend, the simulated CiA 402 drive and the
# simulated Modbus gimbal (its tests share the Modbus backend tests' fixture in tests/modbus).
rotrax_add_test(rotrax_sim_servo_model_test SOURCES servo_model_test.cpp LIBS rotrax::sim)
rotrax_add_test(rotrax_sim_backend_test SOURCES sim_backend_test.cpp LIBS rotrax::sim)
if(ROTRAX_WITH_CAN)
  rotrax_add_test(rotrax_sim_drive_test SOURCES sim_drive_test.cpp LIBS rotrax::sim_can_drive)
  rotrax_add_test(rotrax_sim_drive_cli_test SOURCES sim_drive_cli_test.cpp LIBS rotrax::can)
  target_compile_definitions(rotrax_sim_drive_cli_test PRIVATE ROTRAX_SIM_DRIVE="$<TARGET_FILE:rotrax-sim-drive>")
  add_dependencies(rotrax_sim_drive_cli_test rotrax-sim-drive)
endif()
if(ROTRAX_WITH_MODBUS)
  rotrax_add_test(rotrax_sim_gimbal_test SOURCES gimbal_test.cpp LIBS rotrax::sim_modbus PkgConfig::LIBMODBUS)
  rotrax_add_test(rotrax_sim_gimbal_function_codes_test SOURCES gimbal_function_codes_test.cpp
                  LIBS rotrax::sim_modbus PkgConfig::LIBMODBUS)
  rotrax_add_test(rotrax_sim_gimbal_addressing_test SOURCES gimbal_addressing_test.cpp
                  LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
  rotrax_add_test(rotrax_sim_gimbal_cli_test SOURCES gimbal_cli_test.cpp)
  add_dependencies(rotrax_sim_gimbal_cli_test rotrax-sim-modbus)
endif()
