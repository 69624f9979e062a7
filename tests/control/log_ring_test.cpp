// The SPSC log ring: order, drop-when-full, and a producer/consumer pair on two threads.
#include "rotrax/control/log_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace rotrax {
namespace {

TEST(LogRing, capacity_rounds_up_to_a_power_of_two) {
  EXPECT_EQ(LogRing(5).capacity(), 8U);
  EXPECT_EQ(LogRing(0).capacity(), 2U);
}

TEST(LogRing, pops_in_push_order_and_drops_when_full) {
  LogRing ring(4);
  LogRecord r;
  for (std::uint64_t i = 0; i < 6; ++i) {
    r.cycle = i;
    EXPECT_EQ(ring.push(r), i < 4);
  }
  EXPECT_EQ(ring.dropped(), 2U);
  for (std::uint64_t i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(r));
    EXPECT_EQ(r.cycle, i);
  }
  EXPECT_FALSE(ring.pop(r));
}

TEST(LogRing, drain_thread_delivers_every_record_in_order) {
  LogRing ring(64);
  std::uint64_t expected = 0;
  bool in_order = true;
  {
    LogDrain drain(
        ring,
        [&](const LogRecord& rec) {
          in_order = in_order && rec.cycle == expected;
          ++expected;
        },
        std::chrono::milliseconds(1));
    LogRecord r;
    for (std::uint64_t i = 0; i < 20000; ++i) {
      r.cycle = i;
      while (!ring.push(r)) std::this_thread::yield();
    }
    drain.stop();
  }
  EXPECT_TRUE(in_order);
  EXPECT_EQ(expected, 20000U);
}

}  // namespace
}  // namespace rotrax
