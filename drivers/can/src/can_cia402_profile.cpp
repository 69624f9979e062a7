// The CiA 402 profile of the CAN backend (cyclic synchronous position): node configuration by SDO
// (heartbeat, PDO mapping, mode, interpolation period, limits), bring-up to operation enabled,
// the cycle (RPDO1 [+RPDO2] per drive, then SYNC; TPDO1 [+TPDO2] back), fault detection from the
// node view, and the controlled stop (quick stop confirmed, then disable voltage, NMT pre-op).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "can_backend_detail.hpp"
#include "can_profile.hpp"
#include "rotrax/can/cia402.hpp"

namespace rotrax::can {
namespace {
using namespace canopen;
using cia402::State;
using detail::fmt;
using detail::to_ns;
}  // namespace

std::unique_ptr<CanBackend::Profile> CanBackend::make_cia402_profile(CanBackend& b) {
  return std::make_unique<Cia402Profile>(b);
}

std::vector<FrameStream> CanBackend::Cia402Profile::streams(double rate) const {
  const double n = static_cast<double>(b_.config_.joints.size());
  std::vector<FrameStream> s;
  s.push_back({"SYNC", 0, false, rate});
  s.push_back({"RPDO1", 6, false, n * rate});
  if (b_.config_.velocity_offset) s.push_back({"RPDO2", 4, false, n * rate});
  s.push_back({"TPDO1", 6, false, n * rate});
  if (b_.config_.velocity_feedback) s.push_back({"TPDO2", 4, false, n * rate});
  s.push_back({"heartbeat", 1, false, n / b_.config_.heartbeat_period_s});
  return s;
}

std::vector<RxFilter> CanBackend::Cia402Profile::filters() const {
  std::vector<RxFilter> filters;
  for (std::uint8_t n : b_.node_ids_) {
    for (std::uint32_t id : {emcy_id(n), tpdo_id(1, n), tpdo_id(2, n), sdo_response_id(n), heartbeat_id(n)}) {
      filters.push_back({id, 0x7FF, false});
    }
  }
  // Every heartbeat, so that a wrong node id can be told apart from a silent bus.
  filters.push_back({0x700, 0x780, false});
  return filters;
}

void CanBackend::Cia402Profile::configure(const hal::BackendSetup& setup) {
  if (!interpolation_period(setup.period_s)) {
    throw CanError("CAN backend: the period " + fmt("%g", setup.period_s) +
                   " s cannot be written to 0x60C2 (mantissa 1..255 x 10^-6..10^0 s)");
  }
}

std::string CanBackend::Cia402Profile::drive_name(std::size_t i) const {
  const CanJoint& j = *b_.drives_[i].joint;
  return "node " + std::to_string(j.node) + " (joint '" + j.name + "')";
}

void CanBackend::Cia402Profile::stop() noexcept {
  for (Drive& d : b_.drives_) d.controlword = cia402::kQuickStop;
  send_cycle(b_.bus_->now_ns() + b_.period_ns_);
}

void CanBackend::Cia402Profile::configure_node(const Drive& d) {
  const std::uint8_t n = d.joint->node;
  const double t = b_.config_.sdo_timeout_s;
  Master& m = *b_.master_;
  m.sdo_write(n, {0x1017, 0}, static_cast<std::uint32_t>(std::lround(b_.config_.heartbeat_period_s * 1000.0)), 2, t);
  // PDO n: disable (COB-ID bit 31), transmission type 1 (synchronous, every SYNC), mapping, enable.
  auto map_pdo = [&](std::uint16_t comm, std::uint16_t mapping, std::uint32_t cob, bool used,
                     std::initializer_list<std::uint32_t> entries) {
    m.sdo_write(n, {comm, 1}, 0x80000000u | cob, 4, t);
    if (!used) return;
    m.sdo_write(n, {comm, 2}, 1, 1, t);
    m.sdo_write(n, {mapping, 0}, 0, 1, t);
    std::uint8_t sub = 1;
    for (std::uint32_t e : entries) m.sdo_write(n, {mapping, sub++}, e, 4, t);
    m.sdo_write(n, {mapping, 0}, static_cast<std::uint32_t>(entries.size()), 1, t);
    m.sdo_write(n, {comm, 1}, cob, 4, t);
  };
  map_pdo(0x1400, 0x1600, rpdo_id(1, n), true, {mapping_entry(0x6040, 0, 16), mapping_entry(0x607A, 0, 32)});
  map_pdo(0x1401, 0x1601, rpdo_id(2, n), b_.config_.velocity_offset, {mapping_entry(0x60B1, 0, 32)});
  map_pdo(0x1800, 0x1A00, tpdo_id(1, n), true, {mapping_entry(0x6041, 0, 16), mapping_entry(0x6064, 0, 32)});
  map_pdo(0x1801, 0x1A01, tpdo_id(2, n), b_.config_.velocity_feedback, {mapping_entry(0x606C, 0, 32)});
  try {
    m.sdo_write(n, {0x6060, 0}, 8, 1, t);
  } catch (const CanError& e) {
    throw CanError(std::string(e.what()) + "; the drive refused cyclic synchronous position mode (8)");
  }
  const auto mode = static_cast<std::int8_t>(m.sdo_read(n, {0x6061, 0}, t));
  if (mode != 8) {
    throw CanError("CAN: " + drive_name(static_cast<std::size_t>(&d - b_.drives_.data())) +
                   ": mode display 0x6061 = " + std::to_string(mode) +
                   " after writing 0x6060 = 8: the drive refused cyclic synchronous position mode");
  }
  const InterpolationPeriod ip = *interpolation_period(b_.setup_.period_s);
  m.sdo_write(n, {0x60C2, 1}, ip.mantissa, 1, t);
  m.sdo_write(n, {0x60C2, 2}, static_cast<std::uint8_t>(ip.exponent), 1, t);
  if (d.joint->min_angle) {
    // A negative sign swaps which limit is the lower one in counts.
    std::int32_t lo = d.joint->scale.to_counts(*d.joint->min_angle);
    std::int32_t hi = d.joint->scale.to_counts(*d.joint->max_angle);
    if (lo > hi) std::swap(lo, hi);
    m.sdo_write(n, {0x607D, 1}, static_cast<std::uint32_t>(lo), 4, t);
    m.sdo_write(n, {0x607D, 2}, static_cast<std::uint32_t>(hi), 4, t);
  }
}

void CanBackend::Cia402Profile::send_cycle(std::int64_t deadline_ns) noexcept {
  Master& m = *b_.master_;
  bool dropped = false;
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    Drive& d = b_.drives_[i];
    const std::uint8_t n = d.joint->node;
    dropped |= static_cast<bool>(m.send(rpdo1(n, {d.controlword, d.target}), deadline_ns));
    if (b_.config_.velocity_offset) dropped |= static_cast<bool>(m.send(rpdo2(n, 0), deadline_ns));
  }
  dropped |= static_cast<bool>(m.send(sync(), deadline_ns));
  if (dropped) ++b_.dropped_cycles_;
}

void CanBackend::Cia402Profile::bring_up() {
  Master& m = *b_.master_;
  m.poll();
  std::vector<std::uint32_t> boots;
  for (const NodeStatus& s : m.nodes()) boots.push_back(s.boot_ups);
  for (const Drive& d : b_.drives_) m.nmt(NmtCommand::reset_node, d.joint->node);
  m.wait_boot_up(boots, b_.config_.boot_timeout_s);
  for (const Drive& d : b_.drives_) configure_node(d);
  for (const Drive& d : b_.drives_) m.nmt(NmtCommand::start, d.joint->node);
  // Cycle at the control rate until every drive reports operation enabled.
  const std::int64_t start = b_.bus_->now_ns();
  const std::int64_t deadline = start + to_ns(b_.config_.enable_timeout_s);
  std::int64_t next = start;
  for (Drive& d : b_.drives_) d.controlword = cia402::kNoCommand;
  for (;;) {
    m.poll();
    if (m.bus_state() == BusState::bus_off) throw CanError("CAN " + b_.config_.interface + ": bus-off during enable");
    bool all_enabled = true;
    for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
      Drive& d = b_.drives_[i];
      const NodeStatus& s = m.nodes()[i];
      if (!s.has_status) {
        all_enabled = false;
        continue;
      }
      const State st = cia402::decode(s.statusword);
      all_enabled = all_enabled && st == State::operation_enabled && d.controlword == cia402::kEnableOperation;
      // Hold where the drive is: the target follows the measured position until enabled.
      d.target = s.position;
      d.controlword = cia402::next_enable_command(st, d.controlword);
    }
    if (all_enabled) break;
    const std::int64_t now = b_.bus_->now_ns();
    if (now >= deadline) {
      std::string stuck;
      for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
        const NodeStatus& s = m.nodes()[i];
        if (s.has_status && cia402::decode(s.statusword) == State::operation_enabled) continue;
        char sw[16];
        std::snprintf(sw, sizeof sw, "0x%04X", s.statusword);
        stuck +=
            (stuck.empty() ? "" : "; ") + drive_name(i) + ": " +
            (s.has_status ? std::string(cia402::to_string(cia402::decode(s.statusword))) + " (statusword " + sw + ")"
                          : "no TPDO received (NMT " + std::string(to_string(s.nmt)) + ")");
        if (s.emcy_count > 0) {
          char b[64];
          std::snprintf(b, sizeof b, ", last EMCY 0x%04X (%s)", s.last_emcy.code,
                        std::string(emcy_class(s.last_emcy.code)).c_str());
          stuck += b;
        }
      }
      throw CanError("CAN " + b_.config_.interface + ": not operation enabled within " +
                     fmt("%g", b_.config_.enable_timeout_s) + " s: " + stuck);
    }
    // The first cycles go out before any TPDO: only a SYNC then (nothing to hold yet).
    for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
      if (!m.nodes()[i].has_status) continue;
      Drive& d = b_.drives_[i];
      (void)m.send(rpdo1(d.joint->node, {d.controlword, d.target}), now + b_.period_ns_);
    }
    (void)m.send(sync(), now + b_.period_ns_);
    next += b_.period_ns_;
    while (b_.bus_->wait_readable(next)) m.poll();
  }
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    Drive& d = b_.drives_[i];
    const NodeStatus& s = m.nodes()[i];
    d.boot_ups_at_start = s.boot_ups;
    d.emcy_at_start = s.emcy_count;
    d.prev_position = s.position;
    d.prev_stamp_ns = s.stamp_ns;
  }
}

void CanBackend::Cia402Profile::check_faults() noexcept {
  Master& m = *b_.master_;
  const std::int64_t now = b_.bus_->now_ns();
  const std::int64_t hb_timeout = to_ns(b_.config_.heartbeat_timeout_s);
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    const Drive& d = b_.drives_[i];
    const NodeStatus& s = m.nodes()[i];
    if (s.boot_ups != d.boot_ups_at_start) b_.latch(CanFault::unexpected_boot_up, i, 0);
    if (s.emcy_count != d.emcy_at_start && s.last_emcy.code != 0) b_.latch(CanFault::emcy, i, s.last_emcy.code);
    if (now - s.last_heartbeat_ns > hb_timeout) b_.latch(CanFault::heartbeat_lost, i, 0);
    if (s.nmt != NmtState::operational) b_.latch(CanFault::nmt_state, i, static_cast<std::uint32_t>(s.nmt));
    if (s.statusword & cia402::kFollowingErrorBit) b_.latch(CanFault::following_error, i, s.statusword);
    if (!b_.stopped_ && cia402::decode(s.statusword) != State::operation_enabled)
      b_.latch(CanFault::drive_fault, i, s.statusword);
  }
}

bool CanBackend::Cia402Profile::read(hal::Feedback& out) noexcept {
  Master& m = *b_.master_;
  bool fresh = true;
  std::int64_t stamp = 0;
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    Drive& d = b_.drives_[i];
    NodeStatus& s = m.nodes()[i];
    const JointScale& sc = d.joint->scale;
    fresh = fresh && s.fresh;
    out.position[d.axis] = sc.to_angle(s.position);
    if (b_.config_.velocity_feedback) {
      out.velocity[d.axis] = sc.to_rate(s.velocity);
    } else if (s.fresh && s.stamp_ns > d.prev_stamp_ns) {
      // Backward difference over the receive stamps [counts / s] -> [rad/s].
      const double dt = static_cast<double>(s.stamp_ns - d.prev_stamp_ns) * 1e-9;
      out.velocity[d.axis] = sc.sign * (s.position - d.prev_position) / sc.counts_per_rad() / dt;
    }
    if (s.fresh) {
      d.prev_position = s.position;
      d.prev_stamp_ns = s.stamp_ns;
    }
    s.fresh = false;
    stamp = std::max(stamp, s.stamp_ns);
  }
  out.fresh = fresh;
  out.stamp_ns = stamp;
  return fresh;
}

hal::Status CanBackend::Cia402Profile::write(const Setpoint& sp, bool euler, std::int64_t deadline) noexcept {
  // Every target is converted first: one outside int32 counts latches target_range and the cycle
  // goes out with the last targets (the drives hold; SYNC keeps going). Never clamped.
  std::array<std::int32_t, kMaxAxes> target{};
  std::array<std::int32_t, kMaxAxes> offset{};
  bool in_range = true;
  for (std::size_t i = 0; i < b_.drives_.size() && !b_.stopped_; ++i) {
    const Drive& d = b_.drives_[i];
    const double angle = euler ? sp.euler[static_cast<Eigen::Index>(d.axis)] : sp.joint_pos[d.axis];
    const double rate = euler ? sp.euler_vel[static_cast<Eigen::Index>(d.axis)] : sp.joint_vel[d.axis];
    target[i] = d.target;
    if (!d.joint->scale.try_counts(angle, target[i])) {
      b_.fault_value_ = angle;
      b_.latch(CanFault::target_range, i, 0);
      in_range = false;
    } else if (b_.config_.velocity_offset && !d.joint->scale.try_counts_per_s(rate, offset[i])) {
      b_.fault_value_ = rate;
      b_.latch(CanFault::target_range, i, 0);
      in_range = false;
    }
  }
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    Drive& d = b_.drives_[i];
    const bool follow = !b_.stopped_ && in_range && b_.fault_ != CanFault::target_range;
    if (follow) {
      d.target = target[i];
      d.controlword = cia402::kEnableOperation;
    }
    (void)b_.master_->send(rpdo1(d.joint->node, {d.controlword, d.target}), deadline);
    if (b_.config_.velocity_offset) (void)b_.master_->send(rpdo2(d.joint->node, follow ? offset[i] : 0), deadline);
  }
  (void)b_.master_->send(sync(), deadline);
  return b_.fault_ == CanFault::target_range ? hal::Status::device_fault : hal::Status::ok;
}

void CanBackend::Cia402Profile::quick_stop_and_wait() noexcept {
  Master& m = *b_.master_;
  for (Drive& d : b_.drives_) d.controlword = cia402::kQuickStop;
  b_.quick_stop_cycles_ = 0;
  b_.quick_stop_unconfirmed_ = 0;
  // Without a working bus no drive can confirm: the quick stop goes out once, as before.
  if (b_.fault_ == CanFault::bus_off || b_.fault_ == CanFault::link_down) {
    send_cycle(b_.bus_->now_ns() + b_.period_ns_);
    return;
  }
  // Per drive: wait while it was enabled (operation enabled or already quick stop active) and has
  // not yet confirmed. A drive confirms by reporting quick stop active and then either leaving it
  // (options 1..4: switch on disabled by itself; or a fault) or halting in it (options 5..8:
  // statusword bit 10). A drive that goes straight to switch on disabled coasted (option 0): done.
  std::array<bool, kMaxAxes> waiting{};
  std::array<bool, kMaxAxes> seen_active{};
  std::size_t open = 0;
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    const NodeStatus& s = m.nodes()[i];
    const State st = cia402::decode(s.statusword);
    waiting[i] = s.has_status && (st == State::operation_enabled || st == State::quick_stop_active);
    open += waiting[i] ? 1 : 0;
  }
  const std::int64_t start = b_.bus_->now_ns();
  const std::int64_t deadline = start + to_ns(b_.config_.quick_stop_timeout_s);
  std::int64_t next = start;
  while (open > 0) {
    // RPDO1 keeps the quick-stop controlword and the last target; then SYNC (the drives step their
    // ramps at SYNC and answer with TPDO1).
    send_cycle(b_.bus_->now_ns() + b_.period_ns_);
    ++b_.quick_stop_cycles_;
    next += b_.period_ns_;
    while (b_.bus_->wait_readable(next)) m.poll();
    m.poll();
    for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
      if (!waiting[i]) continue;
      const std::uint16_t sw = m.nodes()[i].statusword;
      const State st = cia402::decode(sw);
      bool done = false;
      if (st == State::quick_stop_active) {
        seen_active[i] = true;
        done = (sw & cia402::kTargetReachedBit) != 0;
      } else if (st != State::operation_enabled) {
        // Left it (ramp ended, or a fault), or never entered it and dropped out (coast).
        done = st != State::fault_reaction_active;
      }
      if (done) {
        waiting[i] = false;
        --open;
      }
    }
    if (open > 0 && b_.bus_->now_ns() >= deadline) break;
  }
  for (std::size_t i = 0; i < b_.drives_.size(); ++i) {
    if (!waiting[i]) continue;
    ++b_.quick_stop_unconfirmed_;
    b_.latch(CanFault::quick_stop_timeout, i, m.nodes()[i].statusword);
  }
}

void CanBackend::Cia402Profile::shutdown() noexcept {
  Master& m = *b_.master_;
  // The controlled stop (quick stop, confirmed), then disable voltage until every drive reports it
  // is no longer switched on (or 20 cycles pass), then NMT pre-operational so that no PDO moves a
  // drive.
  quick_stop_and_wait();
  for (Drive& d : b_.drives_) d.controlword = cia402::kDisableVoltage;
  std::int64_t next = b_.bus_->now_ns();
  for (int cycle = 0; cycle < 20; ++cycle) {
    send_cycle(b_.bus_->now_ns() + b_.period_ns_);
    next += b_.period_ns_;
    while (b_.bus_->wait_readable(next)) m.poll();
    bool all_off = true;
    for (const NodeStatus& s : m.nodes()) {
      const State st = cia402::decode(s.statusword);
      all_off = all_off && (!s.has_status || st == State::switch_on_disabled || st == State::fault ||
                            st == State::not_ready_to_switch_on || st == State::ready_to_switch_on);
    }
    if (all_off && cycle >= 1) break;
  }
  for (const Drive& d : b_.drives_)
    (void)m.send(nmt(NmtCommand::enter_pre_operational, d.joint->node), b_.bus_->now_ns() + b_.period_ns_);
  m.poll();
}

}  // namespace rotrax::can
