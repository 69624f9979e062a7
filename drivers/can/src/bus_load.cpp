#include "rotrax/can/bus_load.hpp"

#include <cstdio>

namespace rotrax::can {

BusLoad estimate_bus_load(const std::vector<FrameStream>& streams, double bitrate) {
  BusLoad load;
  for (const FrameStream& s : streams) {
    const std::uint32_t bits = frame_bits(s.data_bytes, s.extended);
    load.bits_per_s += bits * s.frames_per_s;
    char part[160];
    std::snprintf(part, sizeof part, "%s%s %g/s x %u bit", load.breakdown.empty() ? "" : " + ", s.what.c_str(),
                  s.frames_per_s, bits);
    load.breakdown += part;
  }
  load.fraction = bitrate > 0.0 ? load.bits_per_s / bitrate : 0.0;
  return load;
}

}  // namespace rotrax::can
