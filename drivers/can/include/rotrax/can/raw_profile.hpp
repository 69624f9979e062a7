// The raw-frame profile: devices that take angles in plain CAN frames (no CANopen). One frame
// carries one integer field per axis at a configured byte offset, size, signedness and byte order;
// value = round(angle [rad] * scale [units/rad]), saturated to the field's range.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "rotrax/can/frame.hpp"
#include "rotrax/hal/command.hpp"

namespace rotrax::can {

struct RawField {
  std::uint8_t offset = 0;  // first byte in the frame
  std::uint8_t size = 2;    // bytes: 1, 2 or 4
  bool is_signed = true;
  double scale = 1.0;  // [units/rad], nonzero (negative flips the direction)
};

struct RawLayout {
  std::uint32_t id = 0;
  bool extended = false;
  bool big_endian = false;
  std::uint8_t len = 8;    // DLC of the frame
  std::uint8_t count = 0;  // fields used
  std::array<RawField, kMaxAxes> fields{};
};

// Throws std::invalid_argument naming the field when the layout cannot work (a field past `len`,
// overlapping fields, size not 1/2/4, zero or non-finite scale, id out of range, len > 8).
void validate(const RawLayout& layout);

// `values` [rad] in field order (at least layout.count entries).
[[nodiscard]] Frame encode_raw(const RawLayout& layout, std::span<const double> values) noexcept;
// Fills `values` [rad]; false unless the frame has the layout's id, format and length.
[[nodiscard]] bool decode_raw(const RawLayout& layout, const Frame& f, std::span<double> values) noexcept;

}  // namespace rotrax::can
