// libFuzzer target: the whole simulated Modbus gimbal (sim/modbus_gimbal) over TCP, as a client
// sees it: framing, addressing, the request handler with its exception checks, the one write path
// into the device model, the faults a write to the sim-only registers injects, and the reply
// libmodbus formats. One in-process server on 127.0.0.1 (port 0) for the whole run.
// The first input byte chooses the mode, the rest is sent:
//   even: one request PDU in a correct MBAP header (unit 1 or 0xFF by bit 1). Properties (Modbus
//         Application Protocol Specification V1.1b3, section 7; Messaging on TCP/IP Implementation
//         Guide V1.0b, 3.1.3): exactly one reply arrives, with the request's transaction id,
//         protocol 0, the same unit id and a length that matches its bytes; its function code is
//         the request's, or the request's + 0x80 with exception code 1, 2, 3 or 4; and a normal
//         reply to a read carries 2 bytes per register asked for.
//   odd:  raw bytes (any MBAP header, partial frames) on a fresh connection, half-closed once sent.
//         Properties: the server reads them all and closes that connection, and (faults cleared) it
//         still answers a correct read on the usual connection.
// After every input a write to the fault registers (always served) clears any injected fault, so
// no input can make a later one slow or silent. A missing or malformed reply aborts (a finding).
#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include "gimbal.hpp"

namespace sim = rotrax::sim;

namespace {

constexpr int kReplyTimeoutMs = 5000;  // a reply later than this is a finding (the server is local)

sim::ModbusGimbal& gimbal() {
  static std::unique_ptr<sim::ModbusGimbal> g = [] {
    sim::GimbalOptions o;
    o.port = 0;
    auto p = std::make_unique<sim::ModbusGimbal>(o);
    p->start();
    return p;
  }();
  return *g;
}

[[noreturn]] void finding(const char* what) {
  std::fprintf(stderr, "fuzz_gimbal_server: %s\n", what);
  std::abort();
}

// From 127.0.0.1, or (raw connections) from one of 65 536 loopback source addresses in turn: each
// short connection leaves a TIME_WAIT entry for 60 s, and tens of thousands a minute from one
// address exhaust its local ports (connect then fails with EADDRNOTAVAIL).
int connect_to_gimbal(bool rotate_source = false) {
  static std::uint32_t next_source = 0;
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) finding("socket");
  if (rotate_source) {
    sockaddr_in from{};
    from.sin_family = AF_INET;
    from.sin_addr.s_addr = htonl(0x7F010000u | (next_source++ & 0xFFFFu));  // 127.1.x.y
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&from), sizeof from) != 0) finding("bind a loopback source");
  }
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(gimbal().port());
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  if (rc != 0 && errno == EINTR) {
    // libFuzzer's timer signal interrupted it: the connect goes on; wait for it and take its result.
    pollfd p{fd, POLLOUT, 0};
    int err = 0;
    socklen_t len = sizeof err;
    while (::poll(&p, 1, kReplyTimeoutMs) < 0 && errno == EINTR) {
    }
    rc = ::getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) == 0 && err == 0 ? 0 : -1;
    if (err != 0) errno = err;
  }
  if (rc != 0) {
    std::fprintf(stderr, "fuzz_gimbal_server: connect: %s\n", std::strerror(errno));
    finding("connect: the server is gone");
  }
  const int one = 1;
  ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  return fd;
}

bool send_all(int fd, const std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, p, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;  // libFuzzer's timer signal
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

// Reads exactly n bytes within the timeout; false on a timeout or a closed connection.
bool read_exact(int fd, std::uint8_t* p, std::size_t n) {
  while (n > 0) {
    pollfd f{fd, POLLIN, 0};
    const int ready = ::poll(&f, 1, kReplyTimeoutMs);
    if (ready < 0 && errno == EINTR) continue;  // libFuzzer's timer signal
    if (ready <= 0) return false;
    const ssize_t k = ::recv(fd, p, n, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    p += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

std::vector<std::uint8_t> adu(std::uint16_t tid, std::uint8_t unit, const std::uint8_t* pdu, std::size_t n) {
  std::vector<std::uint8_t> a{
      static_cast<std::uint8_t>(tid >> 8),     static_cast<std::uint8_t>(tid & 0xFF),     0,   0,
      static_cast<std::uint8_t>((n + 1) >> 8), static_cast<std::uint8_t>((n + 1) & 0xFF), unit};
  a.insert(a.end(), pdu, pdu + n);
  return a;
}

// Sends one request and checks the reply's header; returns the reply's PDU (empty: none came).
std::vector<std::uint8_t> transact(int fd, std::uint16_t tid, std::uint8_t unit, const std::uint8_t* pdu,
                                   std::size_t n) {
  const std::vector<std::uint8_t> a = adu(tid, unit, pdu, n);
  if (!send_all(fd, a.data(), a.size())) return {};
  std::uint8_t h[7];
  if (!read_exact(fd, h, sizeof h)) return {};
  const std::size_t len = static_cast<std::size_t>(h[4]) << 8 | h[5];
  if ((static_cast<std::uint16_t>(h[0] << 8 | h[1])) != tid) finding("reply with another transaction id");
  if (h[2] != 0 || h[3] != 0) finding("reply with a protocol id other than 0");
  if (h[6] != unit) finding("reply with another unit id");
  if (len < 2 || len > 254) finding("reply length outside 2..254");
  std::vector<std::uint8_t> r(len - 1);
  if (!read_exact(fd, r.data(), r.size())) finding("reply shorter than its MBAP length");
  return r;
}

void clear_faults(int& fd, std::uint16_t& tid) {
  // FC16, registers 200..201 = 0, 0: the fault control write, served whatever fault is active.
  const std::uint8_t pdu[] = {0x10, 0x00, 200, 0x00, 0x02, 0x04, 0, 0, 0, 0};
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (!transact(fd, ++tid, 1, pdu, sizeof pdu).empty()) return;
    ::close(fd);  // a `disconnect` fault dropped the connection: once more on a new one
    fd = connect_to_gimbal();
  }
  finding("the fault-clearing write got no reply");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static int fd = connect_to_gimbal();
  static std::uint16_t tid = 0;
  if (size < 1) return 0;
  const std::uint8_t mode = data[0];
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  if ((mode & 1) == 0) {
    if (n < 1 || n > 253) return 0;  // a PDU is 1..253 bytes (MODBUS_MAX_PDU_LENGTH)
    const std::uint8_t unit = (mode & 2) != 0 ? 0xFF : 1;
    std::vector<std::uint8_t> r = transact(fd, ++tid, unit, body, n);
    if (r.empty()) {
      // Only an injected `disconnect` (this request's own write took effect at once) may close it.
      ::close(fd);
      fd = connect_to_gimbal();
    } else {
      const std::uint8_t fc = body[0];
      if (r[0] == (fc | 0x80)) {
        if (r.size() != 2 || r[1] < 1 || r[1] > 4) finding("exception reply with a code outside 1..4");
      } else if (r[0] != fc) {
        finding("reply to another function code");
      } else if ((fc == 0x03 || fc == 0x04) && n >= 5) {
        const std::size_t count = static_cast<std::size_t>(body[3]) << 8 | body[4];
        if (r.size() < 2 || r[1] != 2 * count || r.size() != 2 + 2 * count) finding("read reply of the wrong size");
      }
    }
  } else {
    // A fresh connection, half-closed once the bytes are sent: the server reads every byte before
    // it sees the end, then closes its side; waiting for that means all of them were handled.
    const int raw = connect_to_gimbal(true);
    (void)send_all(raw, body, n);
    ::shutdown(raw, SHUT_WR);
    std::uint8_t sink[512];
    for (;;) {
      pollfd f{raw, POLLIN, 0};
      const int ready = ::poll(&f, 1, kReplyTimeoutMs);
      if (ready < 0 && errno == EINTR) continue;  // libFuzzer's timer signal
      if (ready <= 0) finding("the server kept a half-closed connection open");
      const ssize_t k = ::recv(raw, sink, sizeof sink, 0);
      if (k < 0 && errno == EINTR) continue;
      if (k <= 0) break;
    }
    ::close(raw);
    // The raw bytes may hold well-formed writes that injected a fault (a silent or an exception
    // reply): cleared first, then a correct read on the usual connection must be answered.
    clear_faults(fd, tid);
    const std::uint8_t probe[] = {0x03, 0x00, 0x00, 0x00, 0x01};
    std::vector<std::uint8_t> r = transact(fd, ++tid, 1, probe, sizeof probe);
    if (r.empty()) {
      ::close(fd);
      fd = connect_to_gimbal();
      r = transact(fd, ++tid, 1, probe, sizeof probe);
    }
    if (r.size() != 4 || r[0] != 0x03 || r[1] != 2) finding("no correct answer after raw bytes");
  }
  clear_faults(fd, tid);
  return 0;
}
