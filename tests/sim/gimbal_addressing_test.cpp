// The simulated gimbal's addressing: over RTU a request for another unit is ignored and leaves
// the line as it was (libmodbus' own receive would swallow the next request as the other unit's
// reply); over TCP the unit id is honoured (ours, 0xFF, 0) and a frame whose MBAP protocol
// identifier is not 0 is dropped. "No reply" is shown by order, not by waiting: the reply that
// arrives first carries the transaction id of the request after the dropped one.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <memory>
#include <vector>

#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "../modbus/gimbal_fixture.hpp"

namespace rotrax::sim {
namespace {

using modbus::test::rtu_gimbal;
using modbus::test::tcp_gimbal;

TEST(GimbalRtuAddressing, a_request_for_another_unit_leaves_the_line_for_the_next_one) {
  ModbusGimbal g(rtu_gimbal());
  g.start();
  modbus_t* ctx = modbus_new_rtu(g.pty_path().c_str(), 115200, 'N', 8, 1);
  ASSERT_EQ(modbus_connect(ctx), 0);
  modbus_set_response_timeout(ctx, 0, 200000);  // bounds the wait for the reply that never comes
  std::uint16_t v = 0xFFFF;
  for (int round = 0; round < 3; ++round) {
    modbus_set_slave(ctx, 2);
    EXPECT_EQ(modbus_read_registers(ctx, 100, 1, &v), -1);
    EXPECT_EQ(errno, ETIMEDOUT);
    modbus_set_slave(ctx, 1);
    modbus_set_response_timeout(ctx, 2, 0);
    EXPECT_EQ(modbus_read_registers(ctx, 100, 1, &v), 1) << "round " << round << ": " << modbus_strerror(errno);
    EXPECT_EQ(modbus_write_register(ctx, 50, static_cast<std::uint16_t>(round)), 1);
    modbus_set_response_timeout(ctx, 0, 200000);
  }
  EXPECT_EQ(g.snapshot().ignored, 3u);
  modbus_close(ctx);
  modbus_free(ctx);
}

TEST(GimbalRtuAddressing, a_broadcast_write_is_executed_and_not_answered) {
  ModbusGimbal g(rtu_gimbal());
  g.start();
  modbus_t* ctx = modbus_new_rtu(g.pty_path().c_str(), 115200, 'N', 8, 1);
  ASSERT_EQ(modbus_connect(ctx), 0);
  modbus_set_response_timeout(ctx, 0, 200000);  // libmodbus 3.1.6 waits for a reply even to a broadcast
  modbus_set_slave(ctx, MODBUS_BROADCAST_ADDRESS);
  EXPECT_EQ(modbus_write_register(ctx, 50, 1234), -1);
  EXPECT_EQ(errno, ETIMEDOUT);  // no reply came
  modbus_set_slave(ctx, 1);
  modbus_set_response_timeout(ctx, 2, 0);
  std::uint16_t v = 0;
  EXPECT_EQ(modbus_read_registers(ctx, 50, 1, &v), 1);
  EXPECT_EQ(v, 1234);
  modbus_close(ctx);
  modbus_free(ctx);
}

// A plain TCP client writing MBAP frames by hand.
class RawTcp {
 public:
  explicit RawTcp(std::uint16_t port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    timeval tv{5, 0};  // bounds a broken run only
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  }
  ~RawTcp() { ::close(fd_); }
  [[nodiscard]] bool ok() const { return ok_; }
  // FC03 of the statusword, with this transaction id, protocol id and unit id.
  void read_request(std::uint16_t tid, std::uint16_t pid, std::uint8_t unit) {
    const std::uint8_t f[] = {static_cast<std::uint8_t>(tid >> 8),
                              static_cast<std::uint8_t>(tid),
                              static_cast<std::uint8_t>(pid >> 8),
                              static_cast<std::uint8_t>(pid),
                              0,
                              6,
                              unit,
                              0x03,
                              0,
                              100,
                              0,
                              1};
    ASSERT_EQ(::send(fd_, f, sizeof f, 0), static_cast<ssize_t>(sizeof f));
  }
  // The transaction id of the next reply, or -1.
  int reply_tid() {
    std::uint8_t r[11];
    std::size_t got = 0;
    while (got < sizeof r) {
      const ssize_t n = ::recv(fd_, r + got, sizeof r - got, 0);
      if (n <= 0) return -1;
      got += static_cast<std::size_t>(n);
    }
    return (r[0] << 8) | r[1];
  }

 private:
  int fd_ = -1;
  bool ok_ = false;
};

TEST(GimbalTcpAddressing, the_unit_id_is_honoured) {
  GimbalOptions o = tcp_gimbal();
  o.unit_id = 5;
  ModbusGimbal g(o);
  g.start();
  RawTcp c(g.port());
  ASSERT_TRUE(c.ok());
  c.read_request(1, 0, 1);  // another unit: dropped
  c.read_request(2, 0, 5);  // ours
  EXPECT_EQ(c.reply_tid(), 2);
  c.read_request(3, 0, 0xFF);  // "no unit" on TCP
  EXPECT_EQ(c.reply_tid(), 3);
  c.read_request(4, 0, 0);  // also accepted for a device addressed by IP
  EXPECT_EQ(c.reply_tid(), 4);
  EXPECT_EQ(g.snapshot().ignored, 1u);
}

TEST(GimbalTcpAddressing, a_frame_with_another_protocol_id_is_dropped_and_the_link_stays) {
  ModbusGimbal g(tcp_gimbal());
  g.start();
  RawTcp c(g.port());
  ASSERT_TRUE(c.ok());
  c.read_request(7, 1, 1);  // protocol id 1: not Modbus
  c.read_request(8, 0xFFFF, 1);
  c.read_request(9, 0, 1);
  EXPECT_EQ(c.reply_tid(), 9);
  EXPECT_EQ(g.snapshot().ignored, 2u);
  EXPECT_EQ(g.snapshot().connections, 1u);
}

TEST(GimbalTcpAddressing, the_backend_reaches_a_gimbal_with_another_unit_id) {
  GimbalOptions o = tcp_gimbal();
  o.unit_id = 17;
  ModbusGimbal g(o);
  g.start();
  modbus::ModbusConfig c = modbus::test::config_for(g, false);
  c.unit_id = 17;
  modbus::ModbusBackend b(c);
  b.configure(modbus::test::joints_setup());
  EXPECT_NO_THROW(b.activate());
  b.deactivate();
  c.unit_id = 16;
  c.enable_timeout_s = 0.2;
  modbus::ModbusBackend wrong(c);
  wrong.configure(modbus::test::joints_setup());
  EXPECT_THROW(wrong.activate(), hal::BackendError);
}

}  // namespace
}  // namespace rotrax::sim
