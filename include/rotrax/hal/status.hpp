// The one result type of every cyclic backend call.
#pragma once

#include <cstdint>
#include <string_view>

namespace rotrax::hal {

enum class Status : std::uint8_t {
  ok,            // done
  no_data,       // read: nothing new arrived this cycle (not an error by itself)
  timeout,       // the device did not answer within the cycle budget
  comm_error,    // transport failure (socket error, CRC, ENOBUFS after retries, ...)
  device_fault,  // the device reports a fault (CiA 402 fault, Modbus exception, EMCY, ...)
  disconnected,  // the device or link is gone
  not_active,    // called outside activate() .. deactivate()
};

[[nodiscard]] constexpr std::string_view to_string(Status s) noexcept {
  switch (s) {
    case Status::ok: return "ok";
    case Status::no_data: return "no_data";
    case Status::timeout: return "timeout";
    case Status::comm_error: return "comm_error";
    case Status::device_fault: return "device_fault";
    case Status::disconnected: return "disconnected";
    case Status::not_active: return "not_active";
  }
  return "unknown";
}

}  // namespace rotrax::hal
