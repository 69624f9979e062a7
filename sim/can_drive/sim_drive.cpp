// The simulated CiA 402 drive (sim_drive.hpp): object dictionary, power-on and NMT resets, time,
// faults, and the virtual-bus wrapper.
#include "sim_drive.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace rotrax::sim {
namespace {

using namespace can::canopen;
using can::cia402::State;

constexpr std::int64_t kBootDelayNs = 2'000'000;  // [ns] from reset to the boot-up message

}  // namespace

std::optional<DriveFault> parse_drive_fault(std::string_view n) noexcept {
  if (n == "heartbeat_loss") return DriveFault::heartbeat_loss;
  if (n == "emcy") return DriveFault::emcy;
  if (n == "fault") return DriveFault::fault;
  if (n == "following_error") return DriveFault::following_error;
  if (n == "reboot") return DriveFault::reboot;
  return std::nullopt;
}

SimDrive::SimDrive(const SimDriveOptions& options, std::int64_t power_on_ns)
    : options_(options), servo_(options.servo) {
  servo_.reset(options_.initial_position);
  power_on(power_on_ns);
}

double SimDrive::counts_per_rad() const noexcept { return options_.counts_per_rev / (2.0 * std::numbers::pi); }

void SimDrive::init_communication() {
  // The communication area 0x1000-0x1FFF at power-on: predefined connection set, PDOs as rotrax
  // would map them except that every PDO starts disabled (COB-ID bit 31), as many drives ship.
  const std::uint8_t n = options_.node;
  auto add = [&](std::uint16_t index, std::uint8_t sub, std::int64_t value, std::uint8_t size, bool is_signed = false,
                 bool writable = true) {
    od_[od_key(index, sub)] = Entry{value, size, is_signed, writable};
  };
  add(0x1000, 0, 0x00020192, 4, false, false);       // device type: CiA 402 servo drive
  add(0x1001, 0, error_register_, 1, false, false);  // error register
  add(0x1017, 0, options_.heartbeat_ms, 2);
  // Identity: vendor id 0 (none assigned: a simulator), product "402", revision 1.0, serial = node.
  add(0x1018, 0, 4, 1, false, false);
  add(0x1018, 1, 0x00000000, 4, false, false);
  add(0x1018, 2, 0x00000402, 4, false, false);
  add(0x1018, 3, 0x00010000, 4, false, false);
  add(0x1018, 4, n, 4, false, false);
  for (int p = 0; p < 2; ++p) {
    const auto i = static_cast<std::uint16_t>(p);
    add(0x1400 + i, 1, 0x80000000LL | rpdo_id(p + 1, n), 4);
    add(0x1400 + i, 2, 255, 1);
    add(0x1800 + i, 1, 0x80000000LL | tpdo_id(p + 1, n), 4);
    add(0x1800 + i, 2, 255, 1);
    add(0x1800 + i, 3, 0, 2);  // inhibit time [100 us]
    add(0x1800 + i, 5, 0, 2);  // event timer [ms], 0 = off
    add(0x1600 + i, 0, 0, 1);
    add(0x1A00 + i, 0, 0, 1);
    for (std::uint8_t s = 1; s <= 4; ++s) {
      add(0x1600 + i, s, 0, 4);
      add(0x1A00 + i, s, 0, 4);
    }
  }
  tpdo_syncs_ = {};
  tpdo_sent_ = {};
  rpdo_cw_pending_ = false;
}

void SimDrive::power_on(std::int64_t now_ns) {
  od_.clear();
  error_register_ = 0;
  init_communication();
  auto add = [&](std::uint16_t index, std::uint8_t sub, std::int64_t value, std::uint8_t size, bool is_signed = false,
                 bool writable = true) {
    od_[od_key(index, sub)] = Entry{value, size, is_signed, writable};
  };
  add(0x6040, 0, 0, 2);
  add(0x6041, 0, 0, 2, false, false);
  add(0x605A, 0, options_.quick_stop_option, 2, true);
  add(0x6060, 0, 0, 1, true);
  add(0x6061, 0, 0, 1, true, false);
  add(0x6064, 0, 0, 4, true, false);
  add(0x606C, 0, 0, 4, true, false);
  add(0x6065, 0, 0, 4);  // following error window [counts], 0 = off
  add(0x607A, 0, 0, 4, true);
  add(0x6085, 0, std::llround(options_.quick_stop_deceleration * counts_per_rad()), 4);
  add(0x607D, 1, std::numeric_limits<std::int32_t>::min(), 4, true);
  add(0x607D, 2, std::numeric_limits<std::int32_t>::max(), 4, true);
  add(0x60B1, 0, 0, 4, true);
  add(0x60C2, 1, 1, 1);
  add(0x60C2, 2, -3, 1, true);
  nmt_ = NmtState::pre_operational;
  state_ = options_.boot_in_fault ? State::fault : State::switch_on_disabled;
  if (options_.boot_in_fault) error_register_ = 0x01;  // generic error
  controlword_ = can::cia402::kNoCommand;
  following_error_ = false;
  qs_halted_ = false;
  qs_entered_ = false;
  silent_ = false;
  sync_deadline_ns_ = std::numeric_limits<std::int64_t>::max();
  servo_.hold();
  set(0x6064, 0, std::llround(servo_.measured_position() * counts_per_rad()));
  set(0x607A, 0, get(0x6064));
  boot_at_ns_ = options_.no_boot_up ? std::numeric_limits<std::int64_t>::max() : now_ns + kBootDelayNs;
  next_heartbeat_ns_ = std::numeric_limits<std::int64_t>::max();
  publish();
}

void SimDrive::reset_communication(std::int64_t now_ns) {
  init_communication();
  nmt_ = NmtState::pre_operational;
  boot_at_ns_ = options_.no_boot_up ? std::numeric_limits<std::int64_t>::max() : now_ns + kBootDelayNs;
  next_heartbeat_ns_ = std::numeric_limits<std::int64_t>::max();
  publish();
}

void SimDrive::publish() noexcept {
  od_.at(od_key(0x6041, 0)).value = statusword();
  od_.at(od_key(0x1001, 0)).value = error_register_;
}

std::int64_t SimDrive::get(std::uint16_t index, std::uint8_t sub) const { return od_.at(od_key(index, sub)).value; }
void SimDrive::set(std::uint16_t index, std::uint8_t sub, std::int64_t value) {
  od_.at(od_key(index, sub)).value = value;
}

std::int32_t SimDrive::target_counts() const noexcept {
  return static_cast<std::int32_t>(od_.at(od_key(0x607A, 0)).value);
}
std::int32_t SimDrive::position_counts() const noexcept {
  return static_cast<std::int32_t>(od_.at(od_key(0x6064, 0)).value);
}

std::uint16_t SimDrive::statusword() const noexcept {
  std::uint16_t sw = can::cia402::encode(state_) | can::cia402::kRemoteBit;
  if (following_error_) sw |= can::cia402::kFollowingErrorBit;
  if (state_ == State::quick_stop_active && qs_halted_) sw |= can::cia402::kTargetReachedBit;
  return sw;
}

std::int64_t SimDrive::next_event_ns() const noexcept {
  std::int64_t t = std::min({boot_at_ns_, next_heartbeat_ns_, sync_deadline_ns_});
  if (nmt_ != NmtState::operational || silent_) return t;
  for (int p = 1; p <= 2; ++p) {
    if (!tpdo_enabled(p)) continue;
    const auto comm = static_cast<std::uint16_t>(0x1800 + p - 1);
    const std::int64_t type = get(comm, 2);
    const std::int64_t timer_ms = get(comm, 5);
    if (type >= 254 && timer_ms > 0) {
      t = std::min(t, tpdo_sent_[static_cast<std::size_t>(p - 1)]
                          ? tpdo_last_ns_[static_cast<std::size_t>(p - 1)] + timer_ms * 1'000'000
                          : now_ns_);
    }
  }
  return t;
}

void SimDrive::on_time(std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  if (now_ns >= sync_deadline_ns_) {
    sync_deadline_ns_ = std::numeric_limits<std::int64_t>::max();
    if (state_ == State::operation_enabled && !silent_) enter_fault(0x8130, out);
  }
  if (now_ns >= boot_at_ns_) {
    boot_at_ns_ = std::numeric_limits<std::int64_t>::max();
    out.push_back(heartbeat(options_.node, NmtState::boot_up));
    const std::int64_t hb = get(0x1017);
    next_heartbeat_ns_ = hb > 0 ? now_ns + hb * 1'000'000 : std::numeric_limits<std::int64_t>::max();
  }
  if (now_ns >= next_heartbeat_ns_) {
    if (!silent_) out.push_back(heartbeat(options_.node, nmt_));
    const std::int64_t hb = get(0x1017);
    // Keep the schedule (no drift); if time jumped, resume from now.
    next_heartbeat_ns_ =
        hb > 0 ? std::max(next_heartbeat_ns_ + hb * 1'000'000, now_ns + 1) : std::numeric_limits<std::int64_t>::max();
  }
  publish();
  send_event_tpdos(out);
}

void SimDrive::inject(DriveFault fault, std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  switch (fault) {
    case DriveFault::heartbeat_loss: silent_ = true; break;
    case DriveFault::emcy: enter_fault(0x2310, out); break;
    case DriveFault::fault: enter_fault(0, out); break;
    case DriveFault::following_error:
      following_error_ = true;
      enter_fault(0, out);
      break;
    case DriveFault::reboot:
      power_on(now_ns);
      boot_at_ns_ = now_ns;  // the boot-up message right away
      on_time(now_ns, out);
      return;
  }
  publish();
  send_event_tpdos(out);
}

void SimDrive::enter_fault(std::uint16_t emcy_code, std::vector<can::Frame>& out) {
  state_ = State::fault;
  servo_.hold();
  // 0x1001 (CiA 301): bit 0 generic, always with an error; 1 current (0x2xxx), 2 voltage (0x3xxx),
  // 3 temperature (0x4xxx), 4 communication (0x81xx), 5 device profile (0x86xx, 0xFFxx excluded).
  std::uint8_t reg = 0x01;
  switch (emcy_code >> 12) {
    case 0x2: reg |= 0x02; break;
    case 0x3: reg |= 0x04; break;
    case 0x4: reg |= 0x08; break;
    case 0x8: reg |= (emcy_code >> 8) == 0x81 ? 0x10 : 0x20; break;
    default: break;
  }
  error_register_ |= reg;
  if (emcy_code != 0) {
    Emcy e;
    e.node = options_.node;
    e.code = emcy_code;
    e.error_register = error_register_;
    out.push_back(emcy(e));
  }
  publish();
}

VirtualSimDrive::VirtualSimDrive(can::VirtualBus& bus, const SimDriveOptions& options)
    : bus_(bus), drive_(options, bus.now_ns()) {
  out_.reserve(16);
  bus_.attach(*this);
}

VirtualSimDrive::~VirtualSimDrive() { bus_.detach(*this); }

void VirtualSimDrive::flush(can::VirtualBus& bus) {
  // Sending reaches the other nodes (queued by the bus while it is delivering), never this one.
  for (std::size_t i = 0; i < out_.size(); ++i) bus.send_from(this, out_[i]);
  out_.clear();
}

void VirtualSimDrive::on_frame(const can::Frame& frame, can::VirtualBus& bus) {
  drive_.on_frame(frame, bus.now_ns(), out_);
  flush(bus);
}

void VirtualSimDrive::on_time(std::int64_t now_ns, can::VirtualBus& bus) {
  drive_.on_time(now_ns, out_);
  flush(bus);
}

void VirtualSimDrive::inject(DriveFault fault) {
  drive_.inject(fault, bus_.now_ns(), out_);
  flush(bus_);
}

}  // namespace rotrax::sim
