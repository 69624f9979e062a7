# tests for modbus: rotrax_add_test(...) lines
