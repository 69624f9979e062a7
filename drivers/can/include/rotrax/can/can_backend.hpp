// hal::Backend over CAN: CANopen CiA 402 drives in cyclic synchronous position mode (one drive per
// joint), or the raw-frame profile for devices that take angles in plain frames.
//
// CiA 402 bring-up (activate): NMT reset node -> wait for every boot-up -> SDO: heartbeat time
// 0x1017, PDO mapping (RPDO1 0x6040+0x607A, optional RPDO2 0x60B1, TPDO1 0x6041+0x6064, optional
// TPDO2 0x606C, all synchronous), mode 0x6060 = 8 checked on 0x6061, interpolation period 0x60C2,
// software limits 0x607D -> NMT start -> per cycle RPDO1 + SYNC walking each drive through fault
// reset (0->1 edge), shutdown, switch on, enable operation, the target always the measured 0x6064.
// Cycle (write): RPDO1 (+RPDO2) per drive, then SYNC. stop(): quick stop. deactivate(): the
// controlled stop of CiA 402: quick stop, and SYNC + RPDOs go on until every drive that was enabled
// reports quick stop active and then the end of its ramp (0x605A: switch on disabled by itself, or
// halted in quick stop active with statusword bit 10), at most quick_stop_timeout_s; only then
// disable voltage, NMT pre-operational. A drive that does not confirm in time is the fault
// quick_stop_timeout (disable voltage is still sent: nothing stays enabled). Faults (statusword fault or following error, EMCY, heartbeat loss,
// unexpected boot-up or NMT state, bus-off) latch; read() reports them and fault_message() says which.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "rotrax/can/bus_load.hpp"
#include "rotrax/can/candump_log.hpp"
#include "rotrax/can/master.hpp"
#include "rotrax/can/raw_profile.hpp"
#include "rotrax/can/socketcan.hpp"
#include "rotrax/can/transport.hpp"
#include "rotrax/hal/backend.hpp"

namespace rotrax::can {

// Joint angle <-> drive counts: counts = sign * (angle - offset) * gear_ratio * counts_per_rev / (2 pi).
struct JointScale {
  double counts_per_rev = 4096.0;  // [counts/rev] at the motor
  double gear_ratio = 1.0;         // [motor rev / joint rev], > 0
  double sign = 1.0;               // +1 or -1
  double offset = 0.0;             // [rad] joint angle at count 0

  [[nodiscard]] double counts_per_rad() const noexcept {
    return counts_per_rev * gear_ratio / (2.0 * std::numbers::pi);
  }
  // Rounded to the nearest count and saturated to int32 (for values known to be in range).
  [[nodiscard]] std::int32_t to_counts(double angle) const noexcept;
  // Rounded to the nearest count; false (and `out` untouched) when that is outside int32 or NaN.
  [[nodiscard]] bool try_counts(double angle, std::int32_t& out) const noexcept;
  [[nodiscard]] bool try_counts_per_s(double rate, std::int32_t& out) const noexcept;
  [[nodiscard]] double to_angle(std::int32_t counts) const noexcept;
  // [counts/s] <-> [rad/s] (no offset).
  [[nodiscard]] std::int32_t to_counts_per_s(double rate) const noexcept;
  [[nodiscard]] double to_rate(std::int32_t counts_per_s) const noexcept;
};

struct CanJoint {
  std::string name;       // one of BackendSetup::axis_names
  std::uint8_t node = 0;  // CiA 402 profile: CANopen node id 1..127
  JointScale scale;
  std::optional<double> min_angle, max_angle;  // [rad] software limits 0x607D (both or none)
};

enum class CanProfile : std::uint8_t { cia402, raw };

struct CanConfig {
  std::string interface = "can0";
  CanProfile profile = CanProfile::cia402;
  double bitrate = 1e6;               // [bit/s] for the bus-load estimate
  double bus_load_ceiling = 0.70;     // refuse configs estimated above this fraction
  std::vector<CanJoint> joints;       // in any order; matched to the axis names by name
  double heartbeat_period_s = 0.1;    // [s] producer time written to 0x1017
  double heartbeat_timeout_s = 0.35;  // [s] consumer: no heartbeat for this long = lost
  double sdo_timeout_s = 0.2;         // [s] per SDO transfer
  double boot_timeout_s = 2.0;        // [s] wait for boot-up after NMT reset node
  double enable_timeout_s = 1.0;      // [s] to reach operation enabled
  double quick_stop_timeout_s = 2.0;  // [s] in (0, 60]: wait this long for quick stop active and
                                      // the end of the drive's ramp before disable voltage
  double send_budget = 0.3;           // fraction of the period spent retrying a full queue
  int max_dropped_cycles = 3;         // write() fails (comm_error) after this many cycles in a row
                                      // with a dropped frame; fewer are counted and tolerated
  bool velocity_offset = false;       // RPDO2: 0x60B1 from the setpoint's velocity
  bool velocity_feedback = false;     // TPDO2: 0x606C (else velocity from position differences)
  std::string log_path;               // candump-format log of every frame ("" = none)
  // Raw-frame profile: command frame (one field per joint, in `joints` order) and optional feedback.
  RawLayout raw_command;
  std::optional<RawLayout> raw_feedback;
  bool raw_sync = false;  // send a SYNC after each command frame
};

// Opens the transport for an interface name (tests pass a VirtualBus port). The filters are the
// ids the backend listens to (a transport may ignore them).
using TransportFactory =
    std::function<std::unique_ptr<Transport>(const std::string& interface, std::span<const RxFilter> filters)>;
// SocketCan::open + set_filters, errors as CanError with the interface name and what to do.
[[nodiscard]] std::unique_ptr<Transport> open_socketcan(const std::string& interface,
                                                        std::span<const RxFilter> filters);

// Why the backend stopped following (latched until the next activate()).
enum class CanFault : std::uint8_t {
  none,
  drive_fault,      // statusword fault / left operation enabled
  following_error,  // statusword bit 13
  emcy,             // an emergency message with a nonzero code
  heartbeat_lost,
  unexpected_boot_up,  // the node rebooted while running
  nmt_state,           // the node left NMT operational
  bus_off,
  link_down,           // sends fail with something other than a full queue
  quick_stop_timeout,  // on the controlled stop: no quick stop active / ramp end within the timeout
  target_range,        // a target (or velocity offset) outside int32 counts: not sent, never clamped
};
[[nodiscard]] std::string_view to_string(CanFault f) noexcept;

// The largest timeout a config may give [s] (so that every conversion to ns fits int64).
inline constexpr double kMaxTimeoutS = 3600.0;

// A value validate() refuses. key(): its path below `backend` in a job file ("bus_load_ceiling",
// "joints[1].node", "raw.command.fields"), so that the config loader can name the file and line;
// expected(): what the value should be, in the loader's words. what(): the message for callers
// that build a CanConfig in code.
class CanConfigError : public CanError {
 public:
  CanConfigError(std::string key, const std::string& what, std::string expected);
  [[nodiscard]] const std::string& key() const noexcept { return key_; }
  [[nodiscard]] const std::string& expected() const noexcept { return expected_; }

 private:
  std::string key_;
  std::string expected_;
};

// The one validation of a CanConfig (the constructor and the config loader both call it): ranges,
// node ids, raw layouts, timeouts up to kMaxTimeoutS, and that each joint's limits, or +-pi rad
// around its offset without limits, fit int32 counts. Throws CanConfigError naming the key and the bound.
void validate(const CanConfig& config);

class CanBackend final : public hal::Backend {
 public:
  explicit CanBackend(CanConfig config, TransportFactory open = open_socketcan);
  ~CanBackend() override;

  [[nodiscard]] std::string_view type() const noexcept override { return "can"; }
  [[nodiscard]] bool accepts(hal::CommandKind kind) const noexcept override;
  void validate(const hal::BackendSetup& setup) const override;
  void configure(const hal::BackendSetup& setup) override;
  void activate() override;
  [[nodiscard]] hal::Status read(const hal::CycleTime& time, hal::Feedback& out) noexcept override;
  [[nodiscard]] hal::Status write(const hal::CycleTime& time, const Setpoint& sp) noexcept override;
  void stop() noexcept override;
  void deactivate() noexcept override;
  [[nodiscard]] std::vector<std::pair<std::string, double>> counters() const override;
  // The latched fault as text, formatted here from what latch() stored (never on the loop thread).
  [[nodiscard]] std::string last_error() const override;

  [[nodiscard]] const CanConfig& config() const noexcept { return config_; }
  // The estimate configure() checked against the ceiling.
  [[nodiscard]] const BusLoad& bus_load() const noexcept { return load_; }
  [[nodiscard]] CanFault fault() const noexcept { return fault_; }
  // "node 3 (joint 'pan'): EMCY 0x2310 (current)"; empty without a fault. The same as last_error().
  [[nodiscard]] std::string fault_message() const { return last_error(); }
  [[nodiscard]] const Master* master() const noexcept { return master_.get(); }

 private:
  struct Drive {
    const CanJoint* joint = nullptr;
    std::size_t axis = 0;  // index into the setpoint / feedback arrays
    // CiA 402 profile only:
    std::uint16_t controlword = 0;   // last sent
    std::int32_t target = 0;         // [counts] last sent
    std::int32_t prev_position = 0;  // [counts] for the velocity estimate
    std::int64_t prev_stamp_ns = 0;
    std::uint32_t boot_ups_at_start = 0;
    std::uint32_t emcy_at_start = 0;
  };
  // What differs between the profiles (src/can_profile.hpp): one implementation each, chosen once
  // in the constructor.
  class Profile;
  class Cia402Profile;
  class RawProfile;
  static std::unique_ptr<Profile> make_cia402_profile(CanBackend& b);
  static std::unique_ptr<Profile> make_raw_profile(CanBackend& b);

  void check_faults() noexcept;
  void latch(CanFault f, std::size_t drive, std::uint32_t code) noexcept;
  void shutdown_drives() noexcept;

  CanConfig config_;
  TransportFactory open_;
  hal::BackendSetup setup_;
  BusLoad load_;
  std::unique_ptr<Transport> bus_;
  std::unique_ptr<CandumpLog> log_;  // null without log_path
  std::unique_ptr<Master> master_;
  std::unique_ptr<Profile> profile_;  // after master_: destroyed before it (the master may hold it as listener)
  std::vector<Drive> drives_;
  std::vector<std::uint8_t> node_ids_;
  std::int64_t period_ns_ = 1'000'000;
  bool configured_ = false;
  bool active_ = false;
  bool stopped_ = false;
  std::uint64_t cycles_ = 0;
  std::uint64_t dropped_cycles_ = 0;          // cycles in which a frame was dropped
  std::uint64_t quick_stop_cycles_ = 0;       // cycles the last controlled stop waited for the drives
  std::uint64_t quick_stop_unconfirmed_ = 0;  // drives that did not confirm it in time
  double fault_value_ = 0.0;                  // target_range: the angle [rad] or rate [rad/s] refused
  int dropped_in_a_row_ = 0;
  CanFault fault_ = CanFault::none;
  std::uint32_t fault_code_ = 0;
  std::size_t fault_drive_ = 0;     // the drive the latched fault names
  std::uint32_t fault_detail_ = 0;  // its EMCY code, statusword or NMT state
  int dropped_note_ = 0;            // cycles in a row with dropped frames when write() failed on it
};

}  // namespace rotrax::can
