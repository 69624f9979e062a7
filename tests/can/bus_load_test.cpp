// Bus-load estimate: worst-case stuffed frame lengths (Davis et al. 2007, eq. 1).
#include "rotrax/can/bus_load.hpp"

#include <gtest/gtest.h>

namespace rotrax::can {
namespace {

TEST(BusLoad, worst_case_frame_lengths_match_the_published_bounds) {
  // Davis et al. quote 135 bits for 8 data bytes (11-bit id) and 160 bits with a 29-bit id.
  EXPECT_EQ(frame_bits(8), 135u);
  EXPECT_EQ(frame_bits(8, true), 160u);
  // 0 bytes: 34 + 13 + floor(33 / 4) = 55.
  EXPECT_EQ(frame_bits(0), 55u);
  // 6 bytes: 34 + 48 + 13 + floor(81 / 4) = 115.
  EXPECT_EQ(frame_bits(6), 115u);
}

TEST(BusLoad, load_is_the_sum_of_bits_per_second_over_the_bitrate) {
  const BusLoad l = estimate_bus_load({{"SYNC", 0, false, 1000.0}, {"RPDO1", 6, false, 2000.0}}, 1e6);
  EXPECT_DOUBLE_EQ(l.bits_per_s, 55.0 * 1000 + 115.0 * 2000);
  EXPECT_DOUBLE_EQ(l.fraction, (55.0 * 1000 + 115.0 * 2000) / 1e6);
  EXPECT_NE(l.breakdown.find("RPDO1 2000/s x 115 bit"), std::string::npos) << l.breakdown;
}

}  // namespace
}  // namespace rotrax::can
