// The hardware seam: one small interface that the control loop drives and that the simulated,
// CAN and Modbus backends implement. Lifecycle calls may allocate and throw; cyclic calls are
// noexcept, allocation-free and return a Status.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "rotrax/hal/command.hpp"
#include "rotrax/hal/status.hpp"

namespace rotrax::hal {

// Measured state, one entry per axis in the order of BackendSetup::axis_names.
struct Feedback {
  std::int64_t stamp_ns = 0;  // [ns] monotonic time of the measurement (backend's best estimate)
  bool fresh = false;         // new data since the previous read()
  std::uint8_t axis_count = 0;
  std::array<double, kMaxAxes> position{};  // [rad]
  std::array<double, kMaxAxes> velocity{};  // [rad/s]
  std::uint32_t fault_code = 0;             // device-specific code when read() says device_fault
};

// What the loop tells a backend at configure time.
struct BackendSetup {
  CommandKind stream = CommandKind::joints;
  std::vector<std::string> axis_names;  // joints, or the three Euler axes ("e1", "e2", "e3")
  double period_s = 1e-3;               // [s] control period
};

// Thrown by configure()/activate() with a message a user can act on.
class BackendError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Backend {
 public:
  virtual ~Backend() = default;
  Backend() = default;
  Backend(const Backend&) = delete;
  Backend& operator=(const Backend&) = delete;

  [[nodiscard]] virtual std::string_view type() const noexcept = 0;  // "sim", "can", "modbus"
  // The command kinds this backend can stream (configure() refuses the others).
  [[nodiscard]] virtual bool accepts(CommandKind kind) const noexcept = 0;

  // Everything configure() would refuse for this setup (rate, axes, bus load, link capacity),
  // checked without opening a device or a file: `rotrax check` calls it, and configure() calls
  // it first, so check and run refuse the same jobs. Throws BackendError. Not real-time.
  virtual void validate(const BackendSetup& setup) const { (void)setup; }
  // Not real-time. May allocate; throws BackendError.
  virtual void configure(const BackendSetup& setup) = 0;
  // Brings the device up, ready to follow. The device must hold its measured position: the loop
  // reads feedback right after and seeds its command from it. Throws BackendError.
  virtual void activate() = 0;

  // Real-time: noexcept, no allocation, no lock, no logging. `time` is the caller's clock at the
  // call (the loop's clock, real or manual).
  [[nodiscard]] virtual Status read(const CycleTime& time, Feedback& out) noexcept = 0;
  [[nodiscard]] virtual Status write(const CycleTime& time, const Setpoint& sp) noexcept = 0;

  // Cannot fail: bring the device to a standstill now (quick stop / hold), idempotent.
  virtual void stop() noexcept = 0;
  // Disable the device (nothing stays enabled) and release what activate() took. Idempotent.
  virtual void deactivate() noexcept = 0;

  // Backend-specific counters for the run report, as (name, value) pairs. Not real-time.
  [[nodiscard]] virtual std::vector<std::pair<std::string, double>> counters() const { return {}; }
  // What the last failing cyclic call ran into, in words (for the run report), or empty. Not real-time.
  [[nodiscard]] virtual std::string last_error() const { return {}; }
};

}  // namespace rotrax::hal
