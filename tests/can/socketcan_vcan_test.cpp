// SocketCan on a real virtual CAN interface (vcan0, or $ROTRAX_VCAN): delivery, no own echo,
// filters, kernel timestamps, receive-overflow counting, waits, a down interface ($ROTRAX_VCAN_DOWN).
// Needs a kernel with vcan: run by the `vm` tests (sim/vcan_vm), not as a unit test.
#include <time.h>

#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "rotrax/can/socketcan.hpp"

namespace rotrax::can {
namespace {

std::string iface() {
  const char* e = std::getenv("ROTRAX_VCAN");
  return e != nullptr ? e : "vcan0";
}

Frame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  Frame f;
  f.id = id;
  f.len = 2;
  f.data[0] = b0;
  return f;
}

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

TEST(SocketCanVcan, frames_arrive_in_order_at_other_sockets_and_not_back_at_the_sender) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b = SocketCan::open(iface());
  for (std::uint8_t i = 0; i < 5; ++i) ASSERT_FALSE(a.send(frame(0x123, i)));
  Frame f;
  for (std::uint8_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
    ASSERT_FALSE(b.receive(f));
    EXPECT_EQ(f.id, 0x123u);
    EXPECT_EQ(f.len, 2);
    EXPECT_EQ(f.data[0], i);
    EXPECT_FALSE(f.error);
  }
  EXPECT_EQ(a.receive(f), std::errc::resource_unavailable_try_again);
}

TEST(SocketCanVcan, extended_and_remote_frames_keep_their_format) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b = SocketCan::open(iface());
  Frame ext = frame(0x1ABCDEF);
  ext.extended = true;
  Frame rtr = frame(0x701);
  rtr.rtr = true;
  rtr.len = 0;
  ASSERT_FALSE(a.send(ext));
  ASSERT_FALSE(a.send(rtr));
  Frame f;
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  EXPECT_TRUE(f.extended);
  EXPECT_EQ(f.id, 0x1ABCDEFu);
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  EXPECT_TRUE(f.rtr);
  EXPECT_EQ(f.id, 0x701u);
}

TEST(SocketCanVcan, filters_pass_only_the_listed_ids) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b = SocketCan::open(iface());
  const RxFilter only[] = {{0x183, 0x7FF, false}, {0x700, 0x780, false}};
  ASSERT_FALSE(b.set_filters(only));
  for (std::uint32_t id : {0x184u, 0x183u, 0x080u, 0x705u}) ASSERT_FALSE(a.send(frame(id)));
  Frame f;
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  EXPECT_EQ(f.id, 0x183u);
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  EXPECT_EQ(f.id, 0x705u);
  EXPECT_FALSE(b.wait_readable(b.now_ns() + 20'000'000));
}

TEST(SocketCanVcan, frames_carry_kernel_receive_timestamps) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b = SocketCan::open(iface());
  const std::int64_t before = realtime_ns();
  ASSERT_FALSE(a.send(frame(0x100)));
  ASSERT_FALSE(a.send(frame(0x101)));
  Frame f1, f2;
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f1));
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f2));
  const std::int64_t after = realtime_ns();
  // Stamped by the kernel between the send and our read, in order.
  EXPECT_GE(f1.stamp_ns, before);
  EXPECT_LE(f2.stamp_ns, after);
  EXPECT_LE(f1.stamp_ns, f2.stamp_ns);
}

TEST(SocketCanVcan, a_flooded_receive_queue_counts_the_dropped_frames) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b = SocketCan::open(iface());
  constexpr int sent = 20000;  // far more than the default receive buffer holds
  for (int i = 0; i < sent; ++i) {
    // A full send buffer (EAGAIN) or queue (ENOBUFS) is retried: every frame must go out.
    ASSERT_FALSE(send_within(a, frame(0x200), a.now_ns() + 1'000'000'000, 10'000)) << "frame " << i;
  }
  Frame f;
  int received = 0;
  while (!b.receive(f)) ++received;
  EXPECT_LT(received, sent);
  // The kernel's drop count travels with the next frame queued after the drops (SO_RXQ_OVFL).
  ASSERT_FALSE(a.send(frame(0x201)));
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  ++received;
  // Each frame was either received or counted as dropped.
  EXPECT_EQ(static_cast<std::uint64_t>(received) + b.rx_overflows(), static_cast<std::uint64_t>(sent) + 1);
}

TEST(SocketCanVcan, wait_readable_returns_false_at_the_deadline) {
  SocketCan b = SocketCan::open(iface());
  const RxFilter none[] = {{0x7FF, 0x7FF, false}};
  ASSERT_FALSE(b.set_filters(none));
  const std::int64_t t0 = b.now_ns();
  EXPECT_FALSE(b.wait_readable(t0 + 5'000'000));
  EXPECT_GE(b.now_ns(), t0 + 5'000'000);
}

TEST(SocketCanVcan, a_moved_socket_keeps_working) {
  SocketCan a = SocketCan::open(iface());
  SocketCan b0 = SocketCan::open(iface());
  SocketCan b = std::move(b0);
  EXPECT_FALSE(b0.is_open());  // NOLINT(bugprone-use-after-move): the moved-from state is specified
  ASSERT_FALSE(a.send(frame(0x321)));
  Frame f;
  ASSERT_TRUE(b.wait_readable(b.now_ns() + 1'000'000'000));
  ASSERT_FALSE(b.receive(f));
  EXPECT_EQ(f.id, 0x321u);
  EXPECT_EQ(b.name(), iface());
}

TEST(SocketCanVcan, a_down_interface_is_network_down) {
  const char* down = std::getenv("ROTRAX_VCAN_DOWN");
  if (down == nullptr) GTEST_SKIP() << "set ROTRAX_VCAN_DOWN to an interface that exists and is down";
  std::error_code ec;
  (void)SocketCan::open(down, ec);
  EXPECT_EQ(ec, std::errc::network_down);
}

}  // namespace
}  // namespace rotrax::can
