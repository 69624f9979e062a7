// A simulated CiA 402 drive (one axis) speaking CANopen: boot-up message, heartbeat producer, an
// expedited SDO server for the objects rotrax configures (and the CiA 301 mandatory 0x1000, 0x1001,
// 0x1018), PDO mapping, the CiA 402 state machine, cyclic synchronous position with targets taking
// effect at SYNC, and the servo model of the simulated backend. Faults on command.
// Transport-free: frames to send are appended to `out`.
// Files: sim_drive.cpp (the object dictionary, power-on, NMT resets, time, faults, the virtual-bus
// wrapper), sim_drive_wire.cpp (frames received: NMT, SDO server, RPDOs, the controlword and the
// CiA 402 state machine, SYNC, the quick-stop ramp, TPDOs).
//
// Behaviour a master can rely on (CiA 301 / 402):
// - the statusword 0x6041 and error register 0x1001 are current at every call (before any SYNC too);
// - a controlword takes effect when it is received: by SDO at once, by a synchronous RPDO
//   (transmission type 0..240) at the next SYNC, by an event-driven RPDO (254/255) at once;
// - TPDO transmission type 0: at SYNC when the data changed; 1..240: every n-th SYNC; 254/255:
//   on a change (inhibit time sub 3 [100 us]) and on the event timer (sub 5 [ms], 0 = off);
//   252/253 (on RTR) are not supported and never sent;
// - NMT reset communication restores 0x1000-0x1FFF only; reset node restores everything;
// - a fault sends EMCY with its code and error register; a fault reset sends the error reset
//   EMCY (code 0x0000, error register 0).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <optional>
#include <string_view>
#include <vector>

#include "backend/servo_model.hpp"
#include "rotrax/can/canopen.hpp"
#include "rotrax/can/cia402.hpp"
#include "rotrax/can/frame.hpp"
#include "rotrax/can/virtual_bus.hpp"

namespace rotrax::sim {

enum class DriveFault : std::uint8_t {
  heartbeat_loss,   // goes silent: no heartbeat, no PDO, no SDO (a dead or unplugged node)
  emcy,             // EMCY 0x2310 (continuous over-current), then fault
  fault,            // fault state without an EMCY
  following_error,  // statusword bit 13, then fault
  reboot,           // resets itself: boot-up message, pre-operational, switch on disabled
};
// "heartbeat_loss", "emcy", "fault", "following_error", "reboot"; nullopt for others.
[[nodiscard]] std::optional<DriveFault> parse_drive_fault(std::string_view name) noexcept;

struct SimDriveOptions {
  std::uint8_t node = 1;
  double counts_per_rev = 4096.0;  // [counts/rev]
  double initial_position = 0.0;   // [rad]
  ServoParams servo{};
  std::uint16_t heartbeat_ms = 100;  // 0x1017 at power-on
  // Communication watchdog: operation enabled and no SYNC for this long -> fault with EMCY 0x8130
  // (as drives do on a lost master: CiA 402 0x6007 abort connection option). 0 = off.
  std::uint16_t sync_timeout_ms = 100;
  // Faults present from power-on.
  bool refuse_mode = false;                  // SDO write 0x6060 = 8 is aborted (0x06090030)
  std::optional<std::uint16_t> abort_index;  // every SDO on this index is aborted (0x08000022)
  bool sdo_silent = false;                   // never answers SDOs (the client times out)
  bool no_boot_up = false;                   // never sends a boot-up message
  bool boot_in_fault = false;                // comes out of every reset in the fault state
  bool stuck_fault = false;                  // a fault reset does not clear the fault
  // Quick stop (CiA 402 0x605A, 0x6085): after the quick-stop command the drive enters quick stop
  // active and ramps its velocity to 0 at this deceleration, one step per SYNC; then, per the
  // option code, 0 (coast): switch on disabled at once; 1..4: switch on disabled by itself when
  // stopped; 5..8: stays in quick stop active, halted, with statusword bit 10 (target reached).
  std::int16_t quick_stop_option = 2;
  double quick_stop_deceleration = 50.0;  // [rad/s^2] > 0, written to 0x6085 in counts/s^2
  bool ignore_quick_stop = false;         // a faulty drive: never enters quick stop active
};

class SimDrive {
 public:
  SimDrive(const SimDriveOptions& options, std::int64_t power_on_ns);

  void on_frame(const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out);
  [[nodiscard]] std::int64_t next_event_ns() const noexcept;
  void on_time(std::int64_t now_ns, std::vector<can::Frame>& out);

  // Fault on command (takes effect at once).
  void inject(DriveFault fault, std::int64_t now_ns, std::vector<can::Frame>& out);

  [[nodiscard]] std::uint8_t node() const noexcept { return options_.node; }
  [[nodiscard]] can::cia402::State state() const noexcept { return state_; }
  [[nodiscard]] can::canopen::NmtState nmt_state() const noexcept { return nmt_; }
  [[nodiscard]] std::int32_t target_counts() const noexcept;
  [[nodiscard]] std::int32_t position_counts() const noexcept;
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] std::uint64_t syncs() const noexcept { return syncs_; }
  [[nodiscard]] std::uint16_t last_controlword() const noexcept { return controlword_; }
  // Quick-stop ramps that ran to a standstill, and ramps cut short by a command (disable voltage
  // while still moving: on a real drive the motor coasts or the brake drops).
  [[nodiscard]] std::uint32_t quick_stops_completed() const noexcept { return quick_stops_completed_; }
  [[nodiscard]] std::uint32_t quick_stops_cut_short() const noexcept { return quick_stops_cut_short_; }
  // Controlwords that changed the state, in order (for tests of the enable sequence).
  [[nodiscard]] const std::vector<std::uint16_t>& controlword_history() const noexcept { return cw_history_; }

 private:
  struct Entry {
    std::int64_t value = 0;
    std::uint8_t size = 4;
    bool is_signed = false;
    bool writable = true;
  };
  void power_on(std::int64_t now_ns);
  // CiA 301 reset communication: 0x1000-0x1FFF to their power-on values, boot-up, pre-operational.
  void reset_communication(std::int64_t now_ns);
  void init_communication();
  // The state machine's command input, from an SDO or an RPDO (see the top for when).
  void apply_controlword(std::uint16_t cw, std::vector<can::Frame>& out);
  // Event-driven TPDOs (254/255): on a change past the inhibit time, and on the event timer.
  void send_event_tpdos(std::vector<can::Frame>& out);
  [[nodiscard]] can::Frame build_tpdo(int n) const;
  [[nodiscard]] bool tpdo_enabled(int n) const;
  // 0x6041 and 0x1001 from the state (called at the end of every input).
  void publish() noexcept;
  void handle_sdo(const can::canopen::SdoMessage& m, std::vector<can::Frame>& out);
  void handle_rpdo(int n, const can::Frame& f, std::vector<can::Frame>& out);
  void handle_sync(std::vector<can::Frame>& out);
  void send_tpdo(int n, std::vector<can::Frame>& out);
  void enter_fault(std::uint16_t emcy_code, std::vector<can::Frame>& out);
  // The quick-stop ramp, one step of dt [s]; ends it (and leaves the state per 0x605A) at rest.
  void quick_stop_step(double dt);
  [[nodiscard]] std::int64_t get(std::uint16_t index, std::uint8_t sub = 0) const;
  void set(std::uint16_t index, std::uint8_t sub, std::int64_t value);
  [[nodiscard]] double counts_per_rad() const noexcept;

  SimDriveOptions options_;
  ServoModel servo_;
  // The object dictionary's key of (index, sub).
  static constexpr std::uint32_t od_key(std::uint16_t index, std::uint8_t sub) noexcept {
    return (static_cast<std::uint32_t>(index) << 8) | sub;
  }
  std::map<std::uint32_t, Entry> od_;  // od_key(index, sub) -> entry
  can::canopen::NmtState nmt_ = can::canopen::NmtState::pre_operational;
  can::cia402::State state_ = can::cia402::State::switch_on_disabled;
  std::uint16_t controlword_ = can::cia402::kNoCommand;
  std::vector<std::uint16_t> cw_history_;
  bool following_error_ = false;
  bool silent_ = false;
  std::int64_t boot_at_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t next_heartbeat_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t sync_deadline_ns_ = std::numeric_limits<std::int64_t>::max();
  std::int64_t now_ns_ = 0;
  std::uint64_t syncs_ = 0;
  // Quick-stop ramp state: reference position [rad] and velocity [rad/s]; halted once it is 0.
  double qs_position_ = 0.0;
  double qs_velocity_ = 0.0;
  bool qs_halted_ = false;
  bool qs_entered_ = false;  // entered quick stop active since the last SYNC
  std::uint32_t quick_stops_completed_ = 0;
  std::uint32_t quick_stops_cut_short_ = 0;
  std::uint8_t error_register_ = 0;           // 0x1001
  bool rpdo_cw_pending_ = false;              // a synchronous RPDO brought a controlword since the last SYNC
  std::array<std::int64_t, 2> tpdo_syncs_{};  // SYNCs since the last TPDO n (types 1..240)
  std::array<can::Frame, 2> tpdo_last_{};     // last TPDO n sent (types 0, 254, 255)
  std::array<bool, 2> tpdo_sent_{};
  std::array<std::int64_t, 2> tpdo_last_ns_{};
};

// The drive as a node of an in-process VirtualBus.
class VirtualSimDrive final : public can::VirtualNode {
 public:
  VirtualSimDrive(can::VirtualBus& bus, const SimDriveOptions& options);
  ~VirtualSimDrive() override;
  VirtualSimDrive(const VirtualSimDrive&) = delete;
  VirtualSimDrive& operator=(const VirtualSimDrive&) = delete;

  void on_frame(const can::Frame& frame, can::VirtualBus& bus) override;
  [[nodiscard]] std::int64_t next_event_ns() const noexcept override { return drive_.next_event_ns(); }
  void on_time(std::int64_t now_ns, can::VirtualBus& bus) override;
  void inject(DriveFault fault);

  [[nodiscard]] SimDrive& drive() noexcept { return drive_; }

 private:
  void flush(can::VirtualBus& bus);
  can::VirtualBus& bus_;
  SimDrive drive_;
  std::vector<can::Frame> out_;
};

}  // namespace rotrax::sim
