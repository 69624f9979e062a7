// rotrax-sim-modbus: the simulated Modbus gimbal as a program, so rotrax can be tried without
// hardware. `--tcp 127.0.0.1:1502` (default) or `--rtu` (prints the pseudo-terminal to open).
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <string>
#include <unistd.h>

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
    v = std::stoul(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v < lo || v > hi) {
    throw CLI::ValidationError(option, "expected a number in " + std::to_string(lo) + ".." + std::to_string(hi) +
                                           ", got '" + text + "'");
  }
  return v;
}

double real(const std::string& text, const char* option) {
  std::size_t used = 0;
  double v = 0.0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size()) throw CLI::ValidationError(option, "expected a number [rad], got '" + text + "'");
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"rotrax-sim-modbus: a simulated Modbus gimbal (default register map, servo model)"};
  std::string tcp = "127.0.0.1:1502", link, fault = "none", word_order = "high", limit;
  bool rtu = false, listen_all = false;
  rotrax::sim::GimbalOptions opt;
  app.add_option("--tcp", tcp, "serve Modbus TCP on HOST:PORT (port 0: any free port)")->capture_default_str();
  app.add_flag("--rtu", rtu, "serve Modbus RTU on a new pseudo-terminal instead (its path is printed)");
  app.add_option("--link", link, "rtu: also make a symlink at this path to the pseudo-terminal");
  app.add_option("--baud", opt.baud, "rtu: nominal baud rate")->capture_default_str();
  app.add_flag("--listen-all", listen_all, "allow --tcp 0.0.0.0:PORT (all interfaces)");
  app.add_option("--unit-id", opt.unit_id, "Modbus unit id")->capture_default_str()->check(CLI::Range(1, 247));
  app.add_option("--axes", opt.axes, "number of axes")->capture_default_str()->check(CLI::Range(1, 6));
  app.add_option("--limit", limit, "joint limits for every axis, MIN:MAX [rad] (default -pi:pi)");
  app.add_option("--word-order", word_order, "int32 word order: high (high word first) or low")
      ->check(CLI::IsMember({"high", "low"}))->capture_default_str();
  app.add_option("--noise", opt.servo.noise_stddev, "position measurement noise [rad]")->capture_default_str();
  app.add_option("--fault", fault,
                 "inject KIND[:PARAM]: exception[:code], no-reply, slow-reply[:ms], disconnect, frozen-echo, "
                 "frozen-feedback, wrong-word-order, bad-crc (rtu)")->capture_default_str();
  app.add_option("--fault-after", opt.fault_after, "requests served normally before the fault")->capture_default_str();
  try {
    app.parse(argc, argv);
    std::string kind = fault, param;
    if (split(fault, ':', kind, param)) opt.fault_param = static_cast<std::uint16_t>(number(param, "--fault", 0, 65535));
    else kind = fault;
    if (!rotrax::sim::parse_fault(kind, opt.fault)) throw CLI::ValidationError("--fault", "unknown fault '" + kind + "'");
    if (!limit.empty()) {
      std::string lo, hi;
      if (!split(limit, ':', lo, hi)) throw CLI::ValidationError("--limit", "expected MIN:MAX, got '" + limit + "'");
      opt.limits.assign(opt.axes, rotrax::sim::AxisLimits{real(lo, "--limit"), real(hi, "--limit")});
    }
    opt.word_order = word_order == "low" ? rotrax::modbus::WordOrder::low_first : rotrax::modbus::WordOrder::high_first;
    opt.rtu = rtu;
    opt.allow_any_interface = listen_all;
    if (!rtu) {
      std::string port;
      if (!split(tcp, ':', opt.host, port)) throw CLI::ValidationError("--tcp", "expected HOST:PORT, got '" + tcp + "'");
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
    if (rtu && !link.empty()) {
      ::unlink(link.c_str());
      if (::symlink(gimbal.pty_path().c_str(), link.c_str()) != 0) {
        throw std::runtime_error("cannot create the symlink " + link);
      }
    }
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
    if (rtu && !link.empty()) ::unlink(link.c_str());
  } catch (const std::exception& e) {
    std::cerr << "rotrax-sim-modbus: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
