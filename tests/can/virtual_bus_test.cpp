// The in-process bus behaves like SocketCAN where the backend depends on it.
#include "rotrax/can/virtual_bus.hpp"

#include <linux/can/error.h>

#include <gtest/gtest.h>

namespace rotrax::can {
namespace {

Frame frame(std::uint32_t id) {
  Frame f;
  f.id = id;
  f.len = 1;
  return f;
}

TEST(VirtualBus, frames_reach_other_ports_in_order_but_not_the_sender) {
  VirtualBus bus;
  std::error_code ec;
  auto a = bus.open_port(ec);
  auto b = bus.open_port(ec);
  ASSERT_FALSE(a->send(frame(1)));
  ASSERT_FALSE(a->send(frame(2)));
  Frame got;
  EXPECT_EQ(a->receive(got), std::errc::resource_unavailable_try_again);
  ASSERT_FALSE(b->receive(got));
  EXPECT_EQ(got.id, 1u);
  ASSERT_FALSE(b->receive(got));
  EXPECT_EQ(got.id, 2u);
  EXPECT_EQ(b->receive(got), std::errc::resource_unavailable_try_again);
}

TEST(VirtualBus, a_full_receive_queue_drops_and_counts) {
  VirtualBus bus;
  std::error_code ec;
  auto tx = bus.open_port(ec);
  auto rx = bus.open_port(ec, 2);
  for (std::uint32_t i = 0; i < 5; ++i) ASSERT_FALSE(tx->send(frame(i)));
  EXPECT_EQ(rx->rx_overflows(), 3u);
}

TEST(VirtualBus, send_failures_bus_off_and_down_link_look_like_socketcan) {
  VirtualBus bus;
  std::error_code ec;
  auto a = bus.open_port(ec);
  auto b = bus.open_port(ec);
  bus.fail_sends(2);
  EXPECT_EQ(a->send(frame(1)), std::errc::no_buffer_space);
  EXPECT_EQ(a->send(frame(1)), std::errc::no_buffer_space);
  EXPECT_FALSE(a->send(frame(1)));
  bus.set_bus_off(true);
  EXPECT_EQ(a->send(frame(1)), std::errc::no_buffer_space);
  Frame got;
  ASSERT_FALSE(b->receive(got));  // the frame sent before bus-off
  ASSERT_FALSE(b->receive(got));
  EXPECT_TRUE(got.error);
  EXPECT_TRUE(got.id & CAN_ERR_BUSOFF);
  bus.set_down(true);
  EXPECT_EQ(a->send(frame(1)), std::errc::network_down);
  EXPECT_EQ(bus.open_port(ec), nullptr);
  EXPECT_EQ(ec, std::errc::network_down);
}

TEST(VirtualBus, send_within_retries_a_short_storm_and_drops_after_a_long_one) {
  VirtualBus bus;
  std::error_code ec;
  auto a = bus.open_port(ec);
  bus.fail_sends(3);
  EXPECT_FALSE(send_within(*a, frame(1), bus.now_ns() + 300'000));
  bus.fail_sends(100);
  const std::int64_t deadline = bus.now_ns() + 300'000;
  EXPECT_EQ(send_within(*a, frame(1), deadline), std::errc::no_buffer_space);
  // The retries spent the budget on the manual clock, not more.
  EXPECT_LE(bus.now_ns(), deadline);
}

TEST(VirtualBus, error_frames_decode_into_bus_states) {
  EXPECT_EQ(bus_state_after(make_error_frame(CAN_ERR_BUSOFF), BusState::active), BusState::bus_off);
  EXPECT_EQ(bus_state_after(make_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE), BusState::active),
            BusState::passive);
  EXPECT_EQ(bus_state_after(make_error_frame(CAN_ERR_CRTL, CAN_ERR_CRTL_RX_WARNING), BusState::active),
            BusState::warning);
  EXPECT_EQ(bus_state_after(make_error_frame(CAN_ERR_RESTARTED), BusState::bus_off), BusState::active);
  EXPECT_EQ(bus_state_after(make_error_frame(CAN_ERR_LOSTARB), BusState::warning), BusState::warning);
  EXPECT_EQ(bus_state_after(frame(1), BusState::passive), BusState::passive);
}

}  // namespace
}  // namespace rotrax::can
