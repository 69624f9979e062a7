// The Modbus backend: streams joint or Euler setpoints to one Modbus device (TCP or RTU) through
// the register map of register_map.hpp. One libmodbus context, used only by the thread that
// calls the backend (libmodbus contexts are not thread-safe).
// Connection loss, reconnecting with an exponential backoff of our own (never libmodbus'
// MODBUS_ERROR_RECOVERY_LINK):
//  - resume_after_reconnect off (default): read()/write() report `disconnected`, so the loop
//    stops at once; stop() makes one reconnect attempt and commands a hold; later cyclic calls
//    keep reconnecting (backoff) and only ever hold the device.
//  - on: the outage is ridden through: read() reports `no_data` (the loop's feedback watchdog
//    bounds the outage), write() drops the setpoint and reports `ok` (counted in
//    `dropped_while_down`); once reconnected, faults are reset and streaming resumes.
// No cyclic call waits for a TCP connection: a reconnect, and the fresh connection that
// resynchronises the link after a timeout or a bad reply, is a non-blocking connect polled once
// per cycle on the loop's clock (a cycle whose resync is still connecting reports `timeout`).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "rotrax/hal/backend.hpp"
#include "rotrax/modbus/register_map.hpp"

namespace rotrax::modbus {

enum class Transport : std::uint8_t { tcp, rtu };
enum class FeedbackFunction : std::uint8_t { holding, input };  // FC03 or FC04

// Feedback::fault_code when read()/write() report device_fault.
inline constexpr std::uint32_t kFaultExceptionBase = 0x100;   // + the Modbus exception code
inline constexpr std::uint32_t kFaultStalledEcho = 0x201;     // the sequence echo stopped advancing
inline constexpr std::uint32_t kFaultFrozenFeedback = 0x202;  // positions stopped changing while off target
inline constexpr std::uint32_t kFaultSaturated = 0x203;       // a target did not fit in int32 counts
// Otherwise the device's own error code register (kErrorWatchdog, ...).

struct ModbusConfig {
  Transport transport = Transport::tcp;
  std::string host = "127.0.0.1";  // tcp
  std::uint16_t port = 502;        // tcp
  std::string device;              // rtu: serial device path
  SerialFormat serial{};           // rtu
  int unit_id = 1;                 // 1..247 (0 = broadcast is refused: no replies)

  RegisterMap map{};
  WordOrder word_order = WordOrder::high_first;
  std::vector<AxisScaling> axes;  // one per axis, or empty for the defaults on every axis

  bool write_and_read = false;  // FC23 instead of FC16 + FC03/FC04
  FeedbackFunction feedback = FeedbackFunction::holding;

  double response_timeout_s = 0.0;      // [s] per transaction; 0 = 0.8 * period / transactions per cycle
  double turnaround_s = 0.0;            // [s] rtu: device reply delay counted in the rate check
  std::uint16_t watchdog_ms = 0;        // [ms] written to the device; 0 = max(100, 10 periods)
  int stall_cycles = 10;                // reads with an unchanged echo before `stalled` (0 = off)
  double frozen_time_s = 0.1;           // [s] positions identical while off target this long (0 = off)
  double frozen_tolerance = 1e-2;       // [rad] "off target" threshold for the frozen check
  int timeouts_before_disconnect = 5;   // consecutive timeouts that count as a lost link
  double reconnect_initial_s = 0.05;    // [s] first backoff; doubles up to reconnect_max_s
  double reconnect_max_s = 2.0;         // [s]
  bool resume_after_reconnect = false;  // see the header comment
  double enable_timeout_s = 1.0;        // [s] activate(): response timeout and time to report enabled
};

// A Modbus config mistake: `key()` is the job-file key under `backend.` ("unit_id", "host",
// "axes[0].scale", "registers", ...) and `message()` what was expected; what() has both.
class ModbusConfigError : public hal::BackendError {
 public:
  ModbusConfigError(std::string key, const std::string& message);
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& message() const noexcept { return message_; }

 private:
  std::string key_, message_;
};

// Everything the config alone decides, checked once: the job-file loader and the constructor
// call it. Durations are bounded (response, enable timeouts and turnaround at most 60 s,
// spells and backoff at most 3600 s) so no conversion to microseconds or nanoseconds overflows.
// Throws ModbusConfigError.
void validate(const ModbusConfig& cfg);
// And what the job adds: the stream, the axis count, the RTU link budget at the control period.
void validate(const ModbusConfig& cfg, const hal::BackendSetup& setup);

// [s] wire time per cycle of this config over RTU (for the configure-time rate check and reports).
[[nodiscard]] double rtu_cycle_time(const ModbusConfig& cfg, std::size_t axis_count);

class ModbusBackend final : public hal::Backend {
 public:
  explicit ModbusBackend(ModbusConfig cfg);  // validate(cfg): throws ModbusConfigError
  ~ModbusBackend() override;

  [[nodiscard]] std::string_view type() const noexcept override { return "modbus"; }
  [[nodiscard]] bool accepts(hal::CommandKind kind) const noexcept override;
  void validate(const hal::BackendSetup& setup) const override;
  void configure(const hal::BackendSetup& setup) override;
  void activate() override;
  [[nodiscard]] hal::Status read(const hal::CycleTime& time, hal::Feedback& out) noexcept override;
  [[nodiscard]] hal::Status write(const hal::CycleTime& time, const Setpoint& sp) noexcept override;
  void stop() noexcept override;
  void deactivate() noexcept override;
  [[nodiscard]] std::vector<std::pair<std::string, double>> counters() const override;

  // What went wrong last (not real-time): "modbus exception 0x02 illegal data address (FC16
  // write of 16 registers at 0)", "timeout", ... Empty when nothing did.
  [[nodiscard]] std::string last_error() const override;
  // The device state of the last successful feedback (for tests and reports).
  [[nodiscard]] const DeviceState& device_state() const noexcept { return state_; }
  [[nodiscard]] double response_timeout_s() const noexcept { return response_timeout_s_; }

 private:
  // down: no connection (reconnect with backoff); up: transacting; resyncing (TCP): the connection
  // was closed after a timeout or a bad reply and a fresh one is being connected, polled each cycle.
  enum class Link : std::uint8_t { down, up, resyncing };
  enum class Mode : std::uint8_t { following, holding, held_after_reconnect };
  struct Error {
    hal::Status status = hal::Status::ok;
    int errnum = 0;           // errno / libmodbus error, 0 for our own checks
    std::uint32_t fault = 0;  // Feedback::fault_code
    const char* op = "";      // what we were doing
  };

  void open_link();  // throws BackendError
  void close_link() noexcept;
  [[nodiscard]] hal::Status transact_write(bool with_read) noexcept;
  [[nodiscard]] hal::Status transact_read() noexcept;
  [[nodiscard]] hal::Status fail(int errnum, const char* op) noexcept;
  [[nodiscard]] bool resync() noexcept;  // after a timeout or bad reply; false: the link is gone
  [[nodiscard]] hal::Status poll_resync(double wait_s = 0.0) noexcept;  // ok: up again; timeout: pending
  hal::Status lose_link(int errnum, const char* op) noexcept;           // -> down, backoff; disconnected
  [[nodiscard]] hal::Status absorb_feedback() noexcept;                 // decode + device checks
  [[nodiscard]] hal::Status try_reconnect(double wait_s = 0.0) noexcept;
  [[nodiscard]] int poll_connect(double wait_s) noexcept;  // tcp: 1 connected, 0 pending, -1 failed
  void abandon_connect() noexcept;
  [[nodiscard]] bool riding_through() const noexcept;
  void hold_at_measured() noexcept;
  [[nodiscard]] std::int64_t now_ns() const noexcept;    // [ns] the loop's time of this cycle
  [[nodiscard]] static std::int64_t wall_ns() noexcept;  // [ns] monotonic, for durations

  ModbusConfig cfg_;
  std::optional<RegisterCodec> codec_;
  hal::BackendSetup setup_;
  struct Context;  // the libmodbus context (kept out of this header)
  std::unique_ptr<Context> ctx_;
  bool active_ = false;
  Link link_ = Link::down;
  Mode mode_ = Mode::following;
  double response_timeout_s_ = 0.0;
  std::uint16_t watchdog_ms_ = 0;

  std::array<std::uint16_t, 128> tx_{};  // command block
  std::array<std::uint16_t, 128> rx_{};  // feedback block
  bool rx_fresh_ = false;                // rx_ holds an FC23 answer not yet handed to read()
  std::int64_t rx_stamp_ns_ = 0;         // [ns] when rx_ arrived
  Command cmd_{};
  DeviceState state_{};
  std::array<double, kMaxAxes> prev_position_{};  // [rad] last feedback, for the frozen check
  std::uint16_t seq_ = 0;
  std::uint16_t last_echo_ = 0;
  bool wrote_since_read_ = false;
  int stall_count_ = 0;
  std::int64_t frozen_since_ns_ = 0;  // [ns] first read of the current frozen spell, 0 = none
  bool frozen_reported_ = false;
  int timeout_run_ = 0;
  std::int64_t next_reconnect_ns_ = 0;
  std::int64_t cycle_now_ns_ = 0;  // [ns] hal::CycleTime::now_ns of the current cycle
  bool have_cycle_time_ = false;
  int connect_fd_ = -1;                   // tcp: a connect in progress, or -1
  std::int64_t connect_deadline_ns_ = 0;  // [ns] when it is given up
  double backoff_s_ = 0.0;
  Error error_{};

  struct Counts {
    double cycles_written = 0, feedback_reads = 0, timeouts = 0, crc_errors = 0, exceptions = 0, comm_errors = 0,
           disconnects = 0, reconnects = 0, reconnect_attempts = 0, stalls = 0, frozen = 0, saturations = 0,
           dropped_while_down = 0, resyncs = 0, connect_pending = 0, max_transaction_us = 0;
  } counts_;
};

}  // namespace rotrax::modbus
