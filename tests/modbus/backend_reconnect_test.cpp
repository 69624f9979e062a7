// A Modbus TCP reconnect, and the fresh connection that resynchronises the link after a timeout,
// are state machines across cycles, not a blocking connect inside one: with a peer that never
// completes the handshake (a listener whose accept queue is full drops the SYN), every cycle
// returns at once while one connect stays in flight, it is not started again and again, and it
// ends at its deadline on the loop's clock or when the peer takes it.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "gimbal_fixture.hpp"

namespace rotrax::modbus {
namespace {

using test::config_for;
using test::cycle_until;
using test::joints;
using test::joints_setup;
using test::tcp_gimbal;

double counter(const ModbusBackend& b, const std::string& name) {
  for (const auto& [k, v] : b.counters()) {
    if (k == name) return v;
  }
  return -1.0;
}

int connect_to(std::uint16_t port, bool blocking) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | (blocking ? 0 : SOCK_NONBLOCK), 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  (void)::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
  return fd;
}

TEST(BackendTcpReconnect, a_connect_in_flight_spans_cycles_and_is_not_restarted) {
  auto g = std::make_unique<sim::ModbusGimbal>(tcp_gimbal());
  g->start();
  ModbusConfig cfg = config_for(*g, false);
  cfg.enable_timeout_s = 30.0;  // the connect's budget: far more than this test's cycles
  cfg.timeouts_before_disconnect = 1;
  const std::uint16_t port = g->port();
  ModbusBackend b(cfg);
  b.configure(joints_setup());
  b.activate();
  g.reset();  // the gimbal is gone

  // A peer that never completes a handshake on the same port: accept queue of one, filled.
  const int l = ::socket(AF_INET, SOCK_STREAM, 0);
  const int one = 1;
  ::setsockopt(l, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(l, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(l, 0), 0);
  const int filler1 = connect_to(port, true);
  const int filler2 = connect_to(port, false);

  for (int i = 0; i < 100; ++i) {
    (void)b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0}));
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_EQ(counter(b, "reconnects"), 0.0);
  EXPECT_GE(counter(b, "connect_pending"), 10.0);
  EXPECT_LE(counter(b, "reconnect_attempts"), 1.0);  // one connect in flight, polled each cycle
  EXPECT_EQ(b.write(rotrax::test::monotonic_now(), joints({0.0, 0.0, 0.0})), hal::Status::disconnected);
  b.deactivate();
  for (int fd : {filler1, filler2, l}) ::close(fd);
}

// A Modbus TCP read request (FC03, one register at 100) sent by hand on its own connection.
int send_read_request(std::uint16_t port) {
  const int fd = connect_to(port, true);
  const std::uint8_t adu[] = {0x00, 0x01, 0x00, 0x00, 0x00, 0x06, 0x01, 0x03, 0x00, 0x64, 0x00, 0x01};
  EXPECT_EQ(::send(fd, adu, sizeof adu, 0), static_cast<ssize_t>(sizeof adu));
  return fd;
}

hal::CycleTime at(std::int64_t now_ns) { return hal::CycleTime{now_ns, 10'000'000}; }

// The gimbal stops answering and taking connections while it sleeps on a slow reply (its one
// server thread), and its accept queue is filled: the timeout's resync starts a connect that
// cannot complete. Cycle times are the test's own (the backend's clock is the loop's).
class BackendTcpResync : public ::testing::Test {
 protected:
  void SetUp() override {
    gimbal = std::make_unique<sim::ModbusGimbal>(tcp_gimbal());
    gimbal->start();
    cfg = config_for(*gimbal, false);
    cfg.response_timeout_s = 0.02;
    cfg.timeouts_before_disconnect = 0;  // only the connect's deadline bounds the resync
    cfg.enable_timeout_s = 5.0;          // that deadline: max(enable_timeout_s, response timeout)
    backend = std::make_unique<ModbusBackend>(cfg);
    backend->configure(joints_setup());
    backend->activate();
    t0 = rotrax::test::monotonic_now().now_ns;
  }
  void TearDown() override {
    backend->deactivate();
    for (int fd : fds) ::close(fd);
  }
  // The gimbal asleep for `ms`, its accept queue (8) full.
  void stall_gimbal(std::uint16_t ms) {
    gimbal->inject(sim::GimbalFault::slow_reply, ms);
    fds.push_back(send_read_request(gimbal->port()));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the server thread is asleep now
    for (int i = 0; i < 12; ++i) fds.push_back(connect_to(gimbal->port(), false));
    gimbal->inject(sim::GimbalFault::none);  // what it answers once awake
  }

  std::unique_ptr<sim::ModbusGimbal> gimbal;
  ModbusConfig cfg;
  std::unique_ptr<ModbusBackend> backend;
  std::int64_t t0 = 0;
  std::vector<int> fds;
};

TEST_F(BackendTcpResync, a_resync_connect_spans_cycles_and_ends_at_its_deadline_on_the_loop_clock) {
  stall_gimbal(1000);  // long enough for the cycles below (wall time: a few ms)
  hal::Feedback fb;
  ModbusBackend& b = *backend;
  EXPECT_EQ(b.read(at(t0), fb), hal::Status::timeout);  // no reply: the resync's connect starts
  EXPECT_EQ(counter(b, "resyncs"), 1.0);
  for (int i = 1; i <= 20; ++i) {  // cycles 10 ms apart on the loop's clock: each one a poll
    const std::int64_t t = t0 + i * 10'000'000;
    EXPECT_EQ(b.read(at(t), fb), hal::Status::timeout);
    EXPECT_EQ(b.write(at(t), joints({0.0, 0.0, 0.0})), hal::Status::timeout);
  }
  EXPECT_EQ(counter(b, "connect_pending"), 40.0);
  EXPECT_EQ(counter(b, "resyncs"), 1.0);   // one connect, polled; never restarted
  EXPECT_EQ(counter(b, "timeouts"), 1.0);  // the one transaction that timed out
  EXPECT_EQ(counter(b, "disconnects"), 0.0);
  EXPECT_THAT(b.last_error(), ::testing::HasSubstr("resync"));
  // Just before the deadline (5 s after the resync started, on the loop's clock) still pending;
  // past it the link is lost (then reconnected with backoff, as any lost link).
  EXPECT_EQ(b.read(at(t0 + 4'990'000'000), fb), hal::Status::timeout);
  EXPECT_EQ(b.read(at(t0 + 5'010'000'000), fb), hal::Status::disconnected);
  EXPECT_EQ(counter(b, "disconnects"), 1.0);
  EXPECT_EQ(counter(b, "reconnect_attempts"), 0.0);
}

TEST_F(BackendTcpResync, a_peer_that_comes_back_takes_the_resync_connect_and_cycles_go_on) {
  stall_gimbal(300);
  hal::Feedback fb;
  ModbusBackend& b = *backend;
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), hal::Status::timeout);
  // The gimbal wakes, accepts the queued connections one per loop, and the connect's SYN is
  // retransmitted into the freed queue (after about 1 s): the cycles after that transact again on
  // the new connection. The count bounds a broken run; it is no timing criterion.
  EXPECT_TRUE(cycle_until(b, joints({0.0, 0.0, 0.0}),
                          [](hal::Status r, hal::Status w) { return r == hal::Status::ok && w == hal::Status::ok; }));
  EXPECT_GE(counter(b, "connect_pending"), 1.0);
  EXPECT_EQ(counter(b, "resyncs"), 1.0);
  EXPECT_EQ(counter(b, "disconnects"), 0.0);
  EXPECT_EQ(counter(b, "reconnect_attempts"), 0.0);
  EXPECT_EQ(b.read(rotrax::test::monotonic_now(), fb), hal::Status::ok);
}

}  // namespace
}  // namespace rotrax::modbus
