// The target stream's reader thread (rotrax/stream/target_reader.hpp): poll() on the source and a
// wake-up pipe, lines split at '\n' (standard input) or one per datagram (UDP).
#include "rotrax/stream/target_reader.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace rotrax::stream {

namespace {

constexpr std::size_t kChunk = 65536;

[[noreturn]] void bad_source(std::string_view source, const std::string& why) {
  throw std::invalid_argument("--targets '" + std::string(source) + "': " + why +
                              " (expected - for standard input or udp:ADDRESS:PORT, for example udp:127.0.0.1:5005)");
}

}  // namespace

TargetReader::TargetReader(std::string_view source, std::size_t capacity) : queue_(capacity) {
  if (source == "-") {
    fd_ = STDIN_FILENO;
  } else if (source.substr(0, 4) == "udp:") {
    const std::string_view rest = source.substr(4);
    const std::size_t colon = rest.rfind(':');
    if (colon == std::string_view::npos) bad_source(source, "no port");
    const std::string address(rest.substr(0, colon));
    const std::string_view port_text = rest.substr(colon + 1);
    unsigned port = 0;
    const auto [p, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (port_text.empty() || ec != std::errc() || p != port_text.data() + port_text.size() || port > 65535) {
      bad_source(source, "the port must be a number in 0..65535, got '" + std::string(port_text) + "'");
    }
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<std::uint16_t>(port));
    if (inet_pton(AF_INET, address.c_str(), &addr.sin_addr) != 1) {
      bad_source(source, "'" + address + "' is not an IPv4 address");
    }
    fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
    if (fd_ < 0) throw std::system_error(errno, std::generic_category(), "--targets: socket");
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
      const int e = errno;
      ::close(fd_);
      throw std::system_error(e, std::generic_category(), "--targets: cannot bind " + std::string(source.substr(4)));
    }
    sockaddr_in bound{};
    socklen_t len = sizeof bound;
    ::getsockname(fd_, reinterpret_cast<sockaddr*>(&bound), &len);
    port_ = ntohs(bound.sin_port);
    udp_ = true;
  } else {
    bad_source(source, "unknown source");
  }
  if (::pipe2(wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
    const int e = errno;
    if (udp_) ::close(fd_);
    throw std::system_error(e, std::generic_category(), "--targets: pipe");
  }
}

TargetReader::~TargetReader() {
  stop();
  if (udp_ && fd_ >= 0) ::close(fd_);
  for (int fd : wake_) {
    if (fd >= 0) ::close(fd);
  }
}

void TargetReader::start() {
  if (!thread_.joinable()) thread_ = std::thread([this] { run(); });
}

void TargetReader::stop() noexcept {
  stopping_.store(true);
  const char b = 1;
  (void)!::write(wake_[1], &b, 1);
  if (thread_.joinable()) thread_.join();
  state_.store(ReaderState::ended, std::memory_order_release);
}

void TargetReader::run() noexcept {
  if (udp_) {
    read_udp();
  } else {
    read_stdin();
  }
  state_.store(ReaderState::ended, std::memory_order_release);
}

void TargetReader::handle(std::string_view line) noexcept {
  ++counts_.lines;
  const ParsedLine p = parse_target_line(line);
  if (p.error != LineError::none) {
    ++counts_.rejected;
    ++counts_.by_error[static_cast<std::size_t>(p.error) % counts_.by_error.size()];
    if (counts_.first_error_line == 0) {
      counts_.first_error_line = counts_.lines;
      counts_.first_error = p.error;
      counts_.first_error_column = p.column;
    }
    return;
  }
  if (p.line.kind == LineKind::ignored) {
    ++counts_.ignored;
    return;
  }
  ++counts_.valid;
  TargetLine item = p.line;
  if (item.kind == LineKind::plan && plans_ != nullptr)
    item.plan_slot = static_cast<std::int16_t>(plans_->load(item.plan_path()));
  // Wait for room: the loop pops every cycle (or the run ends and stop() wakes this).
  while (!queue_.push(item)) {
    if (stopping_.load()) return;
    ::usleep(200);
  }
  if (p.line.kind == LineKind::stop) {
    // Nothing after a stop matters (the run stops there): no later line to wait for.
    horizon_.store(std::numeric_limits<double>::infinity(), std::memory_order_release);
  } else if (p.line.has_time && p.line.time > horizon_.load(std::memory_order_relaxed)) {
    horizon_.store(p.line.time, std::memory_order_release);
  }
}

void TargetReader::read_stdin() noexcept {
  std::vector<char> buf(kChunk);
  std::string line;
  bool overlong = false;  // the current line passed kMaxLineLength: skip to its end
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
  while (!stopping_.load()) {
    // Nothing to read right now: idle (on simulated time the loop may go on), then wait.
    if (::poll(fds, 1, 0) == 0) {
      state_.store(ReaderState::idle, std::memory_order_release);
      if (::poll(fds, 2, -1) < 0 && errno != EINTR) break;
      if ((fds[1].revents & POLLIN) != 0) break;
    }
    state_.store(ReaderState::reading, std::memory_order_release);
    const ssize_t n = ::read(fd_, buf.data(), buf.size());
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      counts_.read_error = std::strerror(errno);
      break;
    }
    if (n == 0) break;  // end of file
    for (ssize_t k = 0; k < n; ++k) {
      const char c = buf[static_cast<std::size_t>(k)];
      if (c == '\n') {
        if (overlong) {
          handle(std::string_view(line.data(), kMaxLineLength + 2));  // counted as too_long
        } else {
          handle(line);
        }
        line.clear();
        overlong = false;
      } else if (!overlong) {
        line.push_back(c);
        overlong = line.size() > kMaxLineLength + 1;  // room for a '\r'
      }
    }
  }
  if (!line.empty()) handle(overlong ? std::string_view(line.data(), kMaxLineLength + 2) : std::string_view(line));
}

void TargetReader::read_udp() noexcept {
  std::vector<char> buf(kChunk);
  pollfd fds[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
  while (!stopping_.load()) {
    const ssize_t n = ::recv(fd_, buf.data(), buf.size(), 0);
    if (n >= 0) {
      // One datagram is one line; longer than a line (and its end) is too_long.
      const auto len = static_cast<std::size_t>(n);
      handle(std::string_view(buf.data(), std::min(len, kMaxLineLength + 3)));
      continue;
    }
    if (errno == EINTR) continue;
    if (errno != EAGAIN && errno != EWOULDBLOCK) {
      counts_.read_error = std::strerror(errno);
      break;
    }
    if (::poll(fds, 2, -1) < 0 && errno != EINTR) break;
    if ((fds[1].revents & POLLIN) != 0) break;
  }
}

}  // namespace rotrax::stream
