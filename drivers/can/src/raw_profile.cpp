#include "rotrax/can/raw_profile.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rotrax::can {
namespace {

struct Range {
  double lo, hi;
};
Range range_of(const RawField& f) noexcept {
  const int bits = 8 * f.size;
  if (f.is_signed) return {-std::ldexp(1.0, bits - 1), std::ldexp(1.0, bits - 1) - 1.0};
  return {0.0, std::ldexp(1.0, bits) - 1.0};
}

}  // namespace

void validate(const RawLayout& l) {
  if (l.len > 8) throw std::invalid_argument("raw frame: len " + std::to_string(l.len) + " > 8");
  if (l.id > (l.extended ? 0x1FFFFFFFu : 0x7FFu)) {
    throw std::invalid_argument("raw frame: id " + std::to_string(l.id) + " out of range for " +
                                (l.extended ? "a 29-bit id" : "an 11-bit id"));
  }
  std::uint8_t used = 0;  // bit i = byte i taken
  for (std::size_t i = 0; i < l.count; ++i) {
    const RawField& f = l.fields[i];
    const std::string name = "raw field " + std::to_string(i);
    if (f.size != 1 && f.size != 2 && f.size != 4) throw std::invalid_argument(name + ": size must be 1, 2 or 4 bytes");
    if (f.offset + f.size > l.len) {
      throw std::invalid_argument(name + ": bytes " + std::to_string(f.offset) + ".." +
                                  std::to_string(f.offset + f.size - 1) + " do not fit a " + std::to_string(l.len) +
                                  "-byte frame");
    }
    if (!std::isfinite(f.scale) || f.scale == 0.0)
      throw std::invalid_argument(name + ": scale must be finite and nonzero");
    const auto mask = static_cast<std::uint8_t>(((1u << f.size) - 1u) << f.offset);
    if (used & mask) throw std::invalid_argument(name + ": overlaps another field");
    used = static_cast<std::uint8_t>(used | mask);
  }
}

Frame encode_raw(const RawLayout& l, std::span<const double> values) noexcept {
  Frame f;
  f.id = l.id;
  f.extended = l.extended;
  f.len = l.len;
  for (std::size_t i = 0; i < l.count && i < values.size(); ++i) {
    const RawField& field = l.fields[i];
    const Range r = range_of(field);
    double v = std::round(values[i] * field.scale);
    if (!(v >= r.lo)) v = r.lo;  // NaN saturates low too
    if (v > r.hi) v = r.hi;
    // Two's complement for negative values, then the low `size` bytes.
    const auto raw = static_cast<std::uint32_t>(static_cast<std::int64_t>(v));
    for (std::uint8_t b = 0; b < field.size; ++b) {
      const std::uint8_t byte = static_cast<std::uint8_t>(raw >> (8 * b));
      const std::size_t at = l.big_endian ? field.offset + field.size - 1 - b : field.offset + b;
      f.data[at] = byte;
    }
  }
  return f;
}

bool decode_raw(const RawLayout& l, const Frame& f, std::span<double> values) noexcept {
  if (f.error || f.rtr || f.extended != l.extended || f.id != l.id || f.len != l.len) return false;
  for (std::size_t i = 0; i < l.count && i < values.size(); ++i) {
    const RawField& field = l.fields[i];
    std::uint32_t raw = 0;
    for (std::uint8_t b = 0; b < field.size; ++b) {
      const std::size_t at = l.big_endian ? field.offset + field.size - 1 - b : field.offset + b;
      raw |= static_cast<std::uint32_t>(f.data[at]) << (8 * b);
    }
    std::int64_t v = raw;
    const int bits = 8 * field.size;
    if (field.is_signed && bits < 64 && (raw >> (bits - 1)) & 1u) v -= std::int64_t{1} << bits;  // sign-extend
    values[i] = static_cast<double>(v) / field.scale;
  }
  return true;
}

}  // namespace rotrax::can
