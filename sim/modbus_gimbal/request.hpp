// One Modbus request PDU (function code and data, no header or CRC) decoded into what the
// simulated gimbal is asked to do: pure, no I/O, no state, so it is tested and fuzzed alone.
// Source: Modbus Application Protocol Specification V1.1b3, section 6 (the function codes used
// here: 03, 04, 06, 16, 22, 23) and section 7 (exceptions). The checks follow the order of the
// specification's state diagrams: function code (exception 1), then quantity and byte count
// (exception 3); the address check (exception 2) needs the device's register classes and is the
// device model's (GimbalModel::check_read / write_registers).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace rotrax::sim {

// Modbus exception codes (specification section 7).
inline constexpr std::uint8_t kIllegalFunction = 0x01;
inline constexpr std::uint8_t kIllegalDataAddress = 0x02;
inline constexpr std::uint8_t kIllegalDataValue = 0x03;

struct RegisterRange {
  std::uint32_t start = 0;
  std::uint32_t count = 0;  // 0: none
};

struct Request {
  std::uint8_t function = 0;
  std::uint8_t exception = 0;    // non-zero: answer this exception and do nothing else
  RegisterRange read{};          // FC03, FC04, the read half of FC23
  bool input_registers = false;  // FC04
  RegisterRange write{};         // FC06, FC16, FC22, the write half of FC23
  // FC06, FC16, FC23: the values to write, big-endian, 2 * write.count bytes inside the PDU.
  const std::uint8_t* values = nullptr;
  // FC22: result = (current AND and_mask) OR (or_mask AND NOT and_mask) (specification 6.16).
  bool mask = false;
  std::uint16_t and_mask = 0, or_mask = 0;

  // The i-th value to write, given the register's current content (FC22 needs it).
  [[nodiscard]] std::uint16_t value(std::size_t i, std::uint16_t current) const noexcept;
};

// `pdu` starts at the function code. A PDU too short for its function code is exception 3 (a
// well-framed request whose data does not fit the function).
[[nodiscard]] Request decode_request(std::span<const std::uint8_t> pdu) noexcept;

}  // namespace rotrax::sim
