// Bus load estimate: worst-case frame lengths with bit stuffing (Davis, Burns, Bril, Lukkien,
// "Controller Area Network (CAN) schedulability analysis: refuted, revisited and revised",
// Real-Time Systems 35, 2007, eq. 1: bits = g + 8 s + 13 + floor((g + 8 s - 1) / 4), g = 34 for
// 11-bit ids, 54 for 29-bit ids, s data bytes; 13 = the unstuffed tail incl. 3-bit interframe space).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rotrax::can {

// Worst-case length of one classic frame on the wire [bit].
[[nodiscard]] constexpr std::uint32_t frame_bits(std::uint8_t data_bytes, bool extended = false) noexcept {
  const std::uint32_t g = extended ? 54u : 34u;
  const std::uint32_t s = data_bytes > 8 ? 8u : data_bytes;
  return g + 8 * s + 13 + (g + 8 * s - 1) / 4;
}

// One periodic stream of frames.
struct FrameStream {
  std::string what;         // for the message, e.g. "RPDO1"
  std::uint8_t data_bytes;  // DLC
  bool extended = false;
  double frames_per_s;  // [1/s] all nodes together
};

struct BusLoad {
  double bits_per_s = 0.0;  // [bit/s]
  double fraction = 0.0;    // bits_per_s / bitrate
  std::string breakdown;    // "RPDO1 3 x 1000/s x 111 bit, ..."
};

[[nodiscard]] BusLoad estimate_bus_load(const std::vector<FrameStream>& streams, double bitrate);

}  // namespace rotrax::can
