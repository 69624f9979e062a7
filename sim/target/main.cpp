// rotrax-sim-target: a subject moving on a figure of eight, sent as a target stream to
//   rotrax run config/gimbal_track.yaml --targets udp:127.0.0.1:PORT
// One line per datagram at --rate Hz (README "Online motion"): the subject's orientation as ZYX
// Euler angles, yaw = A sin(w t) and pitch = (A / 2) sin(2 w t) with w = 2 pi / period (a 1:2
// Lissajous curve, a figure of eight), and its world angular velocity as the feed-forward:
// with R = Rz(yaw) Ry(pitch), omega = yaw' z + pitch' Rz(yaw) y. Runs for --duration s (0: until
// SIGINT/SIGTERM), then sends `stop` when --stop is given. Bad arguments: exit 2 with the reason.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

// ADDRESS:PORT with an IPv4 literal and a port in 1..65535.
bool parse_endpoint(const std::string& text, sockaddr_in& out) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string::npos) return false;
  const std::string address = text.substr(0, colon);
  const std::string port = text.substr(colon + 1);
  unsigned p = 0;
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), p);
  if (port.empty() || ec != std::errc() || end != port.data() + port.size() || p == 0 || p > 65535) return false;
  out = sockaddr_in{};
  out.sin_family = AF_INET;
  out.sin_port = htons(static_cast<std::uint16_t>(p));
  return inet_pton(AF_INET, address.c_str(), &out.sin_addr) == 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A subject moving on a figure of eight, sent as a rotrax target stream over UDP"};
  std::string udp;
  double rate = 50.0, amplitude = 0.6, period = 8.0, duration = 0.0;
  bool stop = false;
  app.add_option("--udp", udp, "where to send: ADDRESS:PORT (IPv4), e.g. 127.0.0.1:5005")->required();
  app.add_option("--rate", rate, "targets per second")->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  app.add_option("--amplitude", amplitude, "yaw amplitude A [rad]; pitch moves A/2")
      ->check(CLI::Range(0.0, 1.5))
      ->capture_default_str();
  app.add_option("--period", period, "one figure of eight [s]")->check(CLI::Range(0.5, 3600.0))->capture_default_str();
  app.add_option("--duration", duration, "stop sending after this many seconds (0: until SIGINT/SIGTERM)")
      ->check(CLI::Range(0.0, 86400.0))
      ->capture_default_str();
  app.add_flag("--stop", stop, "send `stop` at the end");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  for (const double v : {rate, amplitude, period, duration}) {
    if (!std::isfinite(v)) {
      std::fprintf(stderr, "rotrax-sim-target: every number must be finite\n");
      return 2;
    }
  }
  sockaddr_in to{};
  if (!parse_endpoint(udp, to)) {
    std::fprintf(stderr,
                 "rotrax-sim-target: --udp '%s': expected ADDRESS:PORT with an IPv4 address and a port in 1..65535\n",
                 udp.c_str());
    return 2;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::perror("rotrax-sim-target: socket");
    return 1;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  const double w = 2.0 * M_PI / period;
  const auto start = std::chrono::steady_clock::now();
  const auto step = std::chrono::duration<double>(1.0 / rate);
  int failed = 0;
  for (long k = 0; g_stop == 0; ++k) {
    const double t = static_cast<double>(k) / rate;
    if (duration > 0.0 && t > duration) break;
    std::this_thread::sleep_until(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(step * k));
    const double yaw = amplitude * std::sin(w * t), yaw_rate = amplitude * w * std::cos(w * t);
    const double pitch = 0.5 * amplitude * std::sin(2.0 * w * t), pitch_rate = amplitude * w * std::cos(2.0 * w * t);
    // omega = yaw' z + pitch' (-sin yaw, cos yaw, 0)
    const double wx = -pitch_rate * std::sin(yaw), wy = pitch_rate * std::cos(yaw), wz = yaw_rate;
    char line[200];
    const int n =
        std::snprintf(line, sizeof line, "euler:ZYX,%.9f,%.9f,0;omega,%.9f,%.9f,%.9f\n", yaw, pitch, wx, wy, wz);
    if (::sendto(fd, line, static_cast<std::size_t>(n), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) < 0)
      ++failed;
  }
  if (stop) {
    const char s[] = "stop\n";
    if (::sendto(fd, s, sizeof s - 1, 0, reinterpret_cast<const sockaddr*>(&to), sizeof to) < 0) ++failed;
  }
  ::close(fd);
  if (failed > 0) std::fprintf(stderr, "rotrax-sim-target: %d datagrams could not be sent\n", failed);
  return failed > 0 ? 1 : 0;
}
