#include "transport.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace rotrax::sim {
namespace {

std::string errno_text(const std::string& what) { return what + ": " + std::strerror(errno); }

// Waits until `fd` is readable or `timeout_s` passed; false on timeout or error.
bool wait_readable(int fd, double timeout_s) noexcept {
  pollfd p{fd, POLLIN, 0};
  timespec ts{};
  const double t = std::max(timeout_s, 0.0);
  ts.tv_sec = static_cast<time_t>(t);
  ts.tv_nsec = static_cast<long>((t - static_cast<double>(ts.tv_sec)) * 1e9);
  for (;;) {
    const int rc = ::ppoll(&p, 1, &ts, nullptr);
    if (rc < 0 && errno == EINTR) continue;
    return rc > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR)) != 0;
  }
}

// Reads exactly n bytes; false on EOF, error or a stall longer than stall_ms between chunks.
bool read_exact(int fd, std::uint8_t* p, std::size_t n, int stall_ms) noexcept {
  std::size_t got = 0;
  while (got < n) {
    if (!wait_readable(fd, 1e-3 * stall_ms)) return false;
    const ssize_t r = ::recv(fd, p + got, n - got, 0);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

// The RTU request length its function code implies (address + PDU + CRC), or 0 when the code
// gives none (or the bytes that would tell have not arrived): then the silence ends the frame.
std::size_t implied_rtu_length(const std::uint8_t* f, std::size_t n) noexcept {
  if (n < 2) return 0;
  switch (f[1]) {
    case 0x01:
    case 0x02:
    case 0x03:
    case 0x04:
    case 0x05:
    case 0x06: return 8;
    case 0x0F:
    case 0x10: return n >= 7 ? 9u + f[6] : 0;
    case 0x16: return 10;
    case 0x17: return n >= 11 ? 13u + f[10] : 0;
    default: return 0;
  }
}

// Reads and forgets bytes until the line has been silent for `silence_s`.
void drain(int fd, double silence_s) noexcept {
  std::uint8_t junk[256];
  while (wait_readable(fd, silence_s)) {
    const ssize_t r = ::read(fd, junk, sizeof junk);
    if (r <= 0 && errno != EINTR) return;
  }
}

}  // namespace

std::uint16_t crc16(std::span<const std::uint8_t> bytes) noexcept {
  std::uint16_t crc = 0xFFFF;
  for (const std::uint8_t b : bytes) {
    crc ^= b;
    for (int i = 0; i < 8; ++i)
      crc = (crc & 1u) != 0 ? static_cast<std::uint16_t>((crc >> 1) ^ 0xA001u) : static_cast<std::uint16_t>(crc >> 1);
  }
  return crc;
}

int open_tcp_listener(const std::string& host, std::uint16_t port, bool allow_any_interface,
                      std::uint16_t& bound_port) {
  in_addr addr{};
  if (inet_pton(AF_INET, host.c_str(), &addr) != 1) {
    throw std::runtime_error("gimbal: '" + host + "' is not an IPv4 address");
  }
  if (addr.s_addr == htonl(INADDR_ANY) && !allow_any_interface) {
    throw std::runtime_error("gimbal: refusing to listen on all interfaces (0.0.0.0) unless asked (--listen-all)");
  }
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(errno_text("gimbal: socket"));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in sa{};
  sa.sin_family = AF_INET;
  sa.sin_port = htons(port);
  sa.sin_addr = addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&sa), sizeof sa) != 0 || ::listen(fd, 8) != 0) {
    const std::string msg = errno_text("gimbal: bind " + host + ":" + std::to_string(port));
    ::close(fd);
    throw std::runtime_error(msg);
  }
  socklen_t len = sizeof sa;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&sa), &len);
  bound_port = ntohs(sa.sin_port);
  return fd;
}

void open_pty(int& master, int& slave, std::string& path) {
  char name[128] = {};
  if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) throw std::runtime_error(errno_text("gimbal: openpty"));
  ::fcntl(master, F_SETFD, FD_CLOEXEC);
  ::fcntl(slave, F_SETFD, FD_CLOEXEC);
  // Raw line discipline on the client end until the client sets its own (no echo, no
  // translation); our copy of the slave stays open so the master never sees a hangup.
  termios tio{};
  ::tcgetattr(slave, &tio);
  ::cfmakeraw(&tio);
  ::tcsetattr(slave, TCSANOW, &tio);
  path = name;
}

Frame read_tcp_adu(int fd, std::span<std::uint8_t> buf, int& length, int stall_ms) noexcept {
  length = 0;
  if (buf.size() < 260) return Frame::closed;
  std::uint8_t* p = buf.data();
  const ssize_t first = ::recv(fd, p, 1, 0);  // readable: EOF shows here
  if (first <= 0) return first < 0 && errno == EINTR ? Frame::drop : Frame::closed;
  if (!read_exact(fd, p + 1, 6, stall_ms)) return Frame::closed;
  const std::size_t follow = static_cast<std::size_t>((p[4] << 8) | p[5]);  // unit id + PDU
  if (follow < 2 || follow > 254) return Frame::closed;                     // no frame boundary to resynchronise on
  if (!read_exact(fd, p + 7, follow - 1, stall_ms)) return Frame::closed;
  length = static_cast<int>(6 + follow);
  return Frame::ok;
}

Frame read_rtu_frame(int fd, std::span<std::uint8_t> buf, int& length, double silence_s) noexcept {
  length = 0;
  if (buf.size() < 256) return Frame::closed;
  std::uint8_t* p = buf.data();
  std::size_t n = 0;
  // A frame the function code sizes may wait a byte timeout for its tail (a loaded machine can
  // split one write); otherwise the silence ends it (at least 5 ms on a pty, whose writes carry
  // no timing of their own).
  const double silence = std::max(silence_s, 5e-3);
  const double tail_wait = 0.05;
  do {
    const ssize_t r = ::read(fd, p + n, 256 - n);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return r == 0 ? Frame::closed : Frame::drop;
    n += static_cast<std::size_t>(r);
    const std::size_t want = implied_rtu_length(p, n);
    if (want != 0 && n >= want) {
      if (n > want) drain(fd, silence);  // bytes past the frame: a babbling peer, not a request
      n = std::min(n, want);
      break;
    }
    if (n == 256) break;
  } while (wait_readable(fd, implied_rtu_length(p, n) != 0 ? tail_wait : silence));
  if (n < 4 || crc16({p, n - 2}) != static_cast<std::uint16_t>(p[n - 2] | (p[n - 1] << 8))) {
    drain(fd, silence);
    return Frame::drop;  // the specification's receiver ignores a frame with a bad CRC
  }
  length = static_cast<int>(n);
  return Frame::ok;
}

}  // namespace rotrax::sim
