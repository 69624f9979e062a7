// A Modbus TCP reconnect is a state machine across cycles, not a blocking connect inside one: with
// a peer that never completes the handshake (a listener whose accept queue is full drops the
// SYN), every cycle returns at once while one connect stays in flight, and it is not started
// again and again.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <memory>
#include <thread>

#include <gtest/gtest.h>

#include "gimbal_fixture.hpp"

namespace rotrax::modbus {
namespace {

using test::config_for;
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

}  // namespace
}  // namespace rotrax::modbus
