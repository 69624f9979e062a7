# rotrax::modbus (placeholder until the Modbus driver lands: issue 6)
add_library(rotrax_modbus INTERFACE)
add_library(rotrax::modbus ALIAS rotrax_modbus)
