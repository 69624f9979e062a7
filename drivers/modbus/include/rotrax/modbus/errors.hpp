// Names for Modbus failures: exception codes (Modbus application protocol V1.1b3, 7) and the
// errno values libmodbus reports, classified into the HAL's Status.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "rotrax/hal/status.hpp"

namespace rotrax::modbus {

// "illegal data address", "gateway target device failed to respond", ... ("unknown exception").
[[nodiscard]] std::string_view exception_name(unsigned code) noexcept;

// How a failed libmodbus call is reported: an exception -> device_fault, ETIMEDOUT -> timeout,
// a broken connection -> disconnected, bad CRC / bad frames and anything else -> comm_error.
[[nodiscard]] hal::Status classify_error(int errnum) noexcept;

// The Modbus exception code carried by a libmodbus errno (1..11), 0 if it is not an exception.
[[nodiscard]] unsigned exception_code(int errnum) noexcept;

// A sentence for a libmodbus errno: "modbus exception 0x02 (illegal data address)",
// "timeout", "bad CRC", "connection reset by peer" ...
[[nodiscard]] std::string describe_error(int errnum);

}  // namespace rotrax::modbus
