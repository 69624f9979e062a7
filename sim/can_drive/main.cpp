// rotrax-sim-drive: a simulated CiA 402 drive on a real CAN interface (e.g. vcan0), so that rotrax
// can be tried with no hardware:  rotrax-sim-drive --iface vcan0 --node 3
#include <poll.h>
#include <signal.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "rotrax/can/socketcan.hpp"
#include "sim_drive.hpp"

namespace {

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct TimedFault {
  rotrax::sim::DriveFault fault;
  double after_s;  // [s] after the drive first reaches operation enabled
  bool done = false;
};

}  // namespace

int main(int argc, char** argv) {
  using namespace rotrax;
  CLI::App app{"Simulated CiA 402 drive (CSP) on a SocketCAN interface"};
  std::string iface = "vcan0";
  int node = 1;
  sim::SimDriveOptions o;
  std::vector<std::string> faults;
  double duration = 0.0;
  int abort_index = -1;
  bool verbose = false;
  app.add_option("--iface", iface, "CAN interface")->capture_default_str();
  app.add_option("--node", node, "CANopen node id")->check(CLI::Range(1, 127))->capture_default_str();
  app.add_option("--counts-per-rev", o.counts_per_rev, "encoder counts per revolution")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--position", o.initial_position, "initial position [rad]")->capture_default_str();
  app.add_option("--bandwidth", o.servo.bandwidth_hz, "servo position-loop bandwidth [Hz]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--heartbeat-ms", o.heartbeat_ms, "heartbeat producer time before the master sets 0x1017 [ms]")
      ->capture_default_str();
  app.add_option("--sync-timeout-ms", o.sync_timeout_ms, "fault when enabled and no SYNC for this long (0 = off)")
      ->capture_default_str();
  app.add_flag("--refuse-mode", o.refuse_mode, "abort the SDO write of mode 8 (CSP)");
  app.add_option("--abort-index", abort_index, "abort every SDO on this object index (e.g. 0x1017)");
  app.add_flag("--sdo-silent", o.sdo_silent, "never answer SDO requests");
  app.add_flag("--no-boot-up", o.no_boot_up, "never send the boot-up message");
  app.add_flag("--boot-in-fault", o.boot_in_fault, "come out of every reset in the fault state");
  app.add_flag("--stuck-fault", o.stuck_fault, "a fault reset does not clear a fault");
  app.add_option("--quick-stop-option", o.quick_stop_option,
                 "quick stop option code 0x605A (0 coast, 1..4 ramp then "
                 "switch on disabled, 5..8 ramp then hold)")
      ->check(CLI::Range(0, 8))
      ->capture_default_str();
  app.add_option("--quick-stop-decel", o.quick_stop_deceleration, "quick-stop deceleration 0x6085 [rad/s^2]")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--ignore-quick-stop", o.ignore_quick_stop, "a faulty drive: never enter quick stop active");
  app.add_option(
      "--fault", faults,
      "KIND@SECONDS after reaching operation enabled; KIND = heartbeat_loss, emcy, fault, following_error, reboot");
  app.add_option("--duration", duration, "exit after this many seconds (0 = run until SIGINT/SIGTERM)");
  app.add_flag("-v,--verbose", verbose, "print state changes");
  // Bad input is exit 2 with a named error, like rotrax itself (not CLI11's own exit codes).
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "rotrax-sim-drive: error: %s (see --help)\n", e.what());
    return 2;
  }
  auto bad = [](const std::string& what) {
    std::fprintf(stderr, "rotrax-sim-drive: error: %s\n", what.c_str());
    return 2;
  };
  o.node = static_cast<std::uint8_t>(node);
  if (abort_index > 0xFFFF)
    return bad("--abort-index: expected an object index 0..0xFFFF, got " + std::to_string(abort_index));
  if (abort_index >= 0) o.abort_index = static_cast<std::uint16_t>(abort_index);
  if (!std::isfinite(o.initial_position)) return bad("--position: expected a finite angle [rad]");
  if (!std::isfinite(o.counts_per_rev)) return bad("--counts-per-rev: expected a finite count");
  if (!std::isfinite(o.servo.bandwidth_hz)) return bad("--bandwidth: expected a finite frequency [Hz]");
  if (!std::isfinite(o.quick_stop_deceleration)) return bad("--quick-stop-decel: expected a finite value [rad/s^2]");
  if (!(duration >= 0.0 && duration <= 1e6)) return bad("--duration: expected 0..1e6 s (0 = until a signal)");

  std::vector<TimedFault> timed;
  for (const std::string& f : faults) {
    const auto at = f.find('@');
    const auto kind = sim::parse_drive_fault(f.substr(0, at));
    const std::string when = at == std::string::npos ? "" : f.substr(at + 1);
    std::size_t used = 0;
    double after = -1.0;
    try {
      after = std::stod(when, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const std::string shown = f.size() > 40 ? f.substr(0, 40) + "..." : f;
    if (!kind || at == std::string::npos) {
      return bad("--fault '" + shown +
                 "': expected KIND@SECONDS, KIND one of heartbeat_loss, emcy, fault, following_error, reboot");
    }
    if (used == 0 || used != when.size() || !(after >= 0.0 && after <= 1e6)) {
      return bad("--fault '" + shown + "': expected a time of 0..1e6 seconds after '@'");
    }
    timed.push_back({*kind, after});
  }

  can::SocketCan bus;
  try {
    bus = can::SocketCan::open(iface);
  } catch (const std::system_error& e) {
    std::fprintf(stderr, "rotrax-sim-drive: %s\n", e.what());
    return 1;
  }
  ::signal(SIGINT, on_signal);
  ::signal(SIGTERM, on_signal);

  const std::int64_t start = bus.now_ns();
  sim::SimDrive drive(o, start);
  std::vector<can::Frame> out;
  std::int64_t enabled_at = -1;
  auto state = drive.state();
  auto flush = [&] {
    for (const can::Frame& f : out) {
      // A full queue on a virtual bus clears within microseconds; a real drive would drop too.
      (void)can::send_within(bus, f, bus.now_ns() + 2'000'000);
    }
    out.clear();
  };
  std::fprintf(stderr, "rotrax-sim-drive: node %d on %s\n", node, iface.c_str());
  while (!g_stop) {
    const std::int64_t now = bus.now_ns();
    if (duration > 0.0 && now - start > static_cast<std::int64_t>(duration * 1e9)) break;
    drive.on_time(now, out);
    flush();
    if (drive.state() == can::cia402::State::operation_enabled && enabled_at < 0) enabled_at = now;
    for (TimedFault& t : timed) {
      if (!t.done && enabled_at >= 0 && now - enabled_at >= static_cast<std::int64_t>(t.after_s * 1e9)) {
        t.done = true;
        if (verbose)
          std::fprintf(stderr, "rotrax-sim-drive: node %d: injecting %s\n", node, faults[&t - timed.data()].c_str());
        drive.inject(t.fault, now, out);
        flush();
      }
    }
    std::int64_t wake = std::min(drive.next_event_ns(), now + 10'000'000);
    (void)bus.wait_readable(wake);
    can::Frame f;
    while (!bus.receive(f)) {
      drive.on_frame(f, bus.now_ns(), out);
      flush();
    }
    if (verbose && drive.state() != state) {
      std::fprintf(stderr, "rotrax-sim-drive: node %d: %s\n", node,
                   std::string(can::cia402::to_string(drive.state())).c_str());
    }
    state = drive.state();
  }
  return 0;
}
