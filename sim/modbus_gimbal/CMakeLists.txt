# modbus_gimbal
