# Modbus: codec units, the backend against the simulated gimbal (TCP loopback, RTU over a pty),
# the control loop over Modbus, and peers written by others (pymodbus, label `peer`).
rotrax_add_test(rotrax_modbus_register_map_test SOURCES register_map_test.cpp LIBS rotrax::modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_errors_test SOURCES errors_test.cpp LIBS rotrax::modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_backend_tcp_test SOURCES backend_tcp_test.cpp LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_backend_rtu_test SOURCES backend_rtu_test.cpp LIBS rotrax::modbus rotrax::sim_modbus PkgConfig::LIBMODBUS)
rotrax_add_test(rotrax_modbus_config_test SOURCES config_test.cpp LIBS rotrax::config rotrax::modbus)
rotrax_add_test(rotrax_modbus_loop_test SOURCES loop_modbus_test.cpp LIBS rotrax::modbus rotrax::sim_modbus)
