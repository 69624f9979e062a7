// rotrax-sim-modbus: the simulated Modbus gimbal as a program, so rotrax can be tried without
// hardware. `--tcp 127.0.0.1:1502` (default) or `--rtu` (prints the pseudo-terminal to open).
// Every argument is checked before anything starts: bad input exits 2 with the option named;
// a failure to serve (port in use, no pty) exits 1. `--link PATH` only ever replaces a link this
// program made (a symlink to /dev/pts/N), never a user's file.
#include <arpa/inet.h>
#include <sys/stat.h>

#include <unistd.h>
#include <cerrno>
#include <climits>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "gimbal.hpp"

namespace {

bool split(const std::string& text, char sep, std::string& a, std::string& b) {
  const auto at = text.rfind(sep);
  if (at == std::string::npos) return false;
  a = text.substr(0, at);
  b = text.substr(at + 1);
  return !a.empty() && !b.empty();
}

// A whole decimal number in [lo, hi], or a CLI11 validation error naming the option.
unsigned long number(const std::string& text, const char* option, unsigned long lo, unsigned long hi) {
  std::size_t used = 0;
  unsigned long v = 0;
  try {
    if (text.empty() || text[0] < '0' || text[0] > '9') throw std::invalid_argument("not a whole number");
    v = std::stoul(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < lo || v > hi) {
    throw CLI::ValidationError(
        option, "expected a number in " + std::to_string(lo) + ".." + std::to_string(hi) + ", got '" + text + "'");
  }
  return v;
}

double real(const std::string& text, const char* option, const char* unit) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v)) {
    throw CLI::ValidationError(option, std::string("expected a finite number ") + unit + ", got '" + text + "'");
  }
  return v;
}

// Whether `path` is a link this program made: a symlink to a pseudo-terminal (/dev/pts/N).
bool is_our_link(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return false;
  char target[PATH_MAX] = {};
  const ssize_t n = ::readlink(path.c_str(), target, sizeof target - 1);
  if (n <= 0) return false;
  const std::string t(target, static_cast<std::size_t>(n));
  const std::string prefix = "/dev/pts/";
  return t.size() > prefix.size() && t.compare(0, prefix.size(), prefix) == 0 &&
         t.find_first_not_of("0123456789", prefix.size()) == std::string::npos;
}

// Points `link` at `target`: made beside it under a temporary name, then renamed over it.
void make_link(const std::string& target, const std::string& link) {
  const std::string tmp = link + ".rotrax-sim-modbus." + std::to_string(::getpid());
  ::unlink(tmp.c_str());
  if (::symlink(target.c_str(), tmp.c_str()) != 0 || ::rename(tmp.c_str(), link.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot create the symlink " + link + ": " + why);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotrax-sim-modbus: a simulated Modbus gimbal (default register map, servo model)"};
  std::string tcp = "127.0.0.1:1502", link, fault = "none", word_order = "high", limit, baud = "115200", unit_id = "1",
              axes = "3", noise = "0", fault_after = "0";
  bool rtu = false, listen_all = false;
  rotrax::sim::GimbalOptions opt;
  auto* tcp_opt = app.add_option("--tcp", tcp, "serve Modbus TCP on HOST:PORT (IPv4; port 0: any free port)")
                      ->capture_default_str();
  app.add_flag("--rtu", rtu, "serve Modbus RTU on a new pseudo-terminal instead (its path is printed)")
      ->excludes(tcp_opt);
  app.add_option("--link", link,
                 "rtu: also make a symlink at this path to the pseudo-terminal (replaces only a link this program "
                 "made, a symlink to /dev/pts/N)");
  app.add_option("--baud", baud, "rtu: nominal baud rate, 300..4000000 (sets the 3.5-character frame gap)")
      ->capture_default_str();
  app.add_flag("--listen-all", listen_all, "allow --tcp 0.0.0.0:PORT (all interfaces)");
  app.add_option("--unit-id", unit_id,
                 "Modbus unit id, 1..247 (rtu: the slave address; tcp: answered with 0xFF and 0, others dropped)")
      ->capture_default_str();
  app.add_option("--axes", axes, "number of axes, 1..6")->capture_default_str();
  app.add_option("--limit", limit, "joint limits for every axis, MIN:MAX [rad] (default -pi:pi)");
  app.add_option("--word-order", word_order, "int32 word order: high (high word first) or low")
      ->check(CLI::IsMember({"high", "low"}))
      ->capture_default_str();
  app.add_option("--noise", noise, "position measurement noise, standard deviation >= 0 [rad]")->capture_default_str();
  app.add_option("--fault", fault,
                 "inject KIND[:PARAM]: exception[:code 1..255], no-reply, slow-reply[:ms 1..65535], disconnect (tcp), "
                 "frozen-echo, frozen-feedback, wrong-word-order, bad-crc (rtu)")
      ->capture_default_str();
  app.add_option("--fault-after", fault_after, "requests served normally before the fault, 0..2^64-1")
      ->capture_default_str();
  try {
    app.parse(argc, argv);
    opt.rtu = rtu;
    opt.allow_any_interface = listen_all;
    opt.unit_id = static_cast<int>(number(unit_id, "--unit-id", 1, 247));
    opt.axes = number(axes, "--axes", 1, rotrax::kMaxAxes);
    opt.baud = static_cast<std::uint32_t>(number(baud, "--baud", 300, 4'000'000));
    opt.servo.noise_stddev = real(noise, "--noise", "[rad]");
    if (opt.servo.noise_stddev < 0.0) throw CLI::ValidationError("--noise", "expected a standard deviation >= 0 [rad]");
    opt.fault_after = number(fault_after, "--fault-after", 0, ULONG_MAX);
    std::string kind = fault, param;
    const bool has_param = split(fault, ':', kind, param);
    if (!has_param) kind = fault;
    if (!rotrax::sim::parse_fault(kind, opt.fault))
      throw CLI::ValidationError("--fault", "unknown fault '" + kind + "'");
    using rotrax::sim::GimbalFault;
    if (has_param) {
      if (opt.fault == GimbalFault::exception) {
        opt.fault_param = static_cast<std::uint16_t>(number(param, "--fault", 1, 255));  // an exception code is a byte
      } else if (opt.fault == GimbalFault::slow_reply) {
        opt.fault_param = static_cast<std::uint16_t>(number(param, "--fault", 1, 65535));  // [ms]
      } else {
        throw CLI::ValidationError("--fault", "'" + kind + "' takes no parameter, got '" + fault + "'");
      }
    }
    if (opt.fault == GimbalFault::bad_crc && !rtu) throw CLI::ValidationError("--fault", "bad-crc is for --rtu");
    if (opt.fault == GimbalFault::disconnect && rtu) throw CLI::ValidationError("--fault", "disconnect is for --tcp");
    if (!limit.empty()) {
      std::string lo, hi;
      if (!split(limit, ':', lo, hi)) throw CLI::ValidationError("--limit", "expected MIN:MAX, got '" + limit + "'");
      const rotrax::sim::AxisLimits l{real(lo, "--limit", "[rad]"), real(hi, "--limit", "[rad]")};
      if (!(l.min < l.max)) throw CLI::ValidationError("--limit", "expected MIN < MAX [rad], got '" + limit + "'");
      opt.limits.assign(opt.axes, l);
    }
    opt.word_order = word_order == "low" ? rotrax::modbus::WordOrder::low_first : rotrax::modbus::WordOrder::high_first;
    if (rtu) {
      if (!link.empty()) {
        struct stat st {};
        if (::lstat(link.c_str(), &st) == 0 && !is_our_link(link)) {
          throw CLI::ValidationError("--link", "refusing to replace '" + link +
                                                   "': it exists and is not a link this program made (a symlink to "
                                                   "/dev/pts/N); remove it or choose another path");
        }
      }
    } else {
      if (!link.empty()) throw CLI::ValidationError("--link", "is for --rtu");
      if (app.count("--baud") != 0) throw CLI::ValidationError("--baud", "is for --rtu");
      std::string port;
      if (!split(tcp, ':', opt.host, port))
        throw CLI::ValidationError("--tcp", "expected HOST:PORT, got '" + tcp + "'");
      in_addr a{};
      if (inet_pton(AF_INET, opt.host.c_str(), &a) != 1) {
        throw CLI::ValidationError("--tcp", "expected an IPv4 address such as 127.0.0.1, got '" + opt.host + "'");
      }
      if (a.s_addr == htonl(INADDR_ANY) && !listen_all) {
        throw CLI::ValidationError("--tcp", "0.0.0.0 listens on all interfaces: add --listen-all to mean it");
      }
      opt.port = static_cast<std::uint16_t>(number(port, "--tcp", 0, 65535));
    }
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::cerr << "rotrax-sim-modbus: " << e.what() << '\n';
    return 2;
  }

  sigset_t sigs;
  sigemptyset(&sigs);
  sigaddset(&sigs, SIGINT);
  sigaddset(&sigs, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &sigs, nullptr);  // before the server thread starts: it inherits the mask
  try {
    rotrax::sim::ModbusGimbal gimbal(opt);
    if (rtu && !link.empty()) make_link(gimbal.pty_path(), link);
    gimbal.start();
    if (rtu) {
      std::cout << "rotrax-sim-modbus: serving rtu on " << gimbal.pty_path() << (link.empty() ? "" : " (" + link + ")");
    } else {
      std::cout << "rotrax-sim-modbus: serving tcp " << opt.host << ':' << gimbal.port();
    }
    std::cout << " (unit " << opt.unit_id << ", " << opt.axes << " axes, fault " << rotrax::sim::to_string(opt.fault)
              << ")" << std::endl;
    int sig = 0;
    sigwait(&sigs, &sig);
    gimbal.stop();
    if (rtu && !link.empty()) {
      // Only our own link: someone may have replaced it meanwhile.
      char target[PATH_MAX] = {};
      const ssize_t n = ::readlink(link.c_str(), target, sizeof target - 1);
      if (n > 0 && std::string(target, static_cast<std::size_t>(n)) == gimbal.pty_path()) ::unlink(link.c_str());
    }
  } catch (const std::exception& e) {
    std::cerr << "rotrax-sim-modbus: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
