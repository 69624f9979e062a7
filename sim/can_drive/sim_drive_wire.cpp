// The simulated CiA 402 drive (sim_drive.hpp): what it does with the frames it receives (NMT,
// SDO server, RPDOs, the controlword and the CiA 402 state machine, SYNC, the quick-stop ramp)
// and the TPDOs it sends.
#include "sim_drive.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numbers>

namespace rotrax::sim {
namespace {

using namespace can::canopen;
using can::cia402::State;

}  // namespace

void SimDrive::on_frame(const can::Frame& f, std::int64_t now_ns, std::vector<can::Frame>& out) {
  now_ns_ = now_ns;
  if (silent_ || f.error) return;
  const std::uint8_t n = options_.node;
  if (const auto cmd = decode_nmt(f)) {
    if (cmd->node != 0 && cmd->node != n) return;
    switch (cmd->command) {
      case NmtCommand::start:
        nmt_ = NmtState::operational;
        tpdo_syncs_ = {};
        break;
      case NmtCommand::stop: nmt_ = NmtState::stopped; break;
      case NmtCommand::enter_pre_operational: nmt_ = NmtState::pre_operational; break;
      case NmtCommand::reset_node: power_on(now_ns); break;
      case NmtCommand::reset_communication: reset_communication(now_ns); break;
    }
    publish();
    return;
  }
  if (boot_at_ns_ != std::numeric_limits<std::int64_t>::max()) return;  // still booting
  if (f.id == sdo_request_id(n)) {
    if (nmt_ == NmtState::stopped || options_.sdo_silent) return;
    if (const auto m = decode_sdo(f)) {
      handle_sdo(*m, out);
    } else {
      out.push_back(sdo_abort(n, {static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8)), f.data[3]},
                              abort_code::bad_command, true));
    }
  } else if (nmt_ == NmtState::operational) {
    if (is_sync(f)) {
      handle_sync(out);
    } else {
      for (int p = 1; p <= 2; ++p) {
        const std::int64_t cob = get(static_cast<std::uint16_t>(0x1400 + p - 1), 1);
        if (!(cob & 0x80000000LL) && f.id == static_cast<std::uint32_t>(cob & 0x7FF) && !f.rtr) handle_rpdo(p, f, out);
      }
    }
  }
  publish();
  send_event_tpdos(out);
}

void SimDrive::handle_sdo(const SdoMessage& m, std::vector<can::Frame>& out) {
  const std::uint8_t n = options_.node;
  if (m.kind == SdoKind::abort) return;
  if (options_.abort_index && *options_.abort_index == m.at.index) {
    out.push_back(sdo_abort(n, m.at, abort_code::device_state, true));
    return;
  }
  const auto it = od_.find(od_key(m.at.index, m.at.sub));
  if (it == od_.end()) {
    const bool index_known = od_.lower_bound(od_key(m.at.index, 0)) != od_.end() &&
                             (od_.lower_bound(od_key(m.at.index, 0))->first >> 8) == m.at.index;
    out.push_back(sdo_abort(n, m.at, index_known ? abort_code::no_sub_index : abort_code::no_object, true));
    return;
  }
  Entry& e = it->second;
  if (m.kind == SdoKind::upload) {
    out.push_back(sdo_upload_reply(n, m.at, static_cast<std::uint32_t>(e.value), e.size));
    return;
  }
  if (m.kind != SdoKind::download) return;
  if (!e.writable) {
    out.push_back(sdo_abort(n, m.at, abort_code::read_only, true));
    return;
  }
  if (m.size != e.size) {
    out.push_back(sdo_abort(n, m.at, abort_code::length_mismatch, true));
    return;
  }
  std::int64_t v = m.value;
  if (e.is_signed && e.size < 8 && (m.value >> (8 * e.size - 1)) & 1u) v -= std::int64_t{1} << (8 * e.size);
  const bool mapping = (m.at.index >= 0x1600 && m.at.index <= 0x1601) || (m.at.index >= 0x1A00 && m.at.index <= 0x1A01);
  if (m.at.index == 0x6060) {
    if (options_.refuse_mode || v != 8) {
      out.push_back(sdo_abort(n, m.at, abort_code::value_range, true));
      return;
    }
    set(0x6061, 0, v);
  } else if (mapping && m.at.sub >= 1) {
    // Only the objects this drive can move through PDOs.
    const auto obj = static_cast<std::uint16_t>(m.value >> 16);
    const bool rx = m.at.index < 0x1A00;
    const bool ok =
        rx ? (obj == 0x6040 || obj == 0x607A || obj == 0x60B1) : (obj == 0x6041 || obj == 0x6064 || obj == 0x606C);
    if (!ok) {
      out.push_back(sdo_abort(n, m.at, abort_code::cannot_map, true));
      return;
    }
  } else if (mapping && m.at.sub == 0) {
    // Total mapped length must fit 8 bytes.
    int bits = 0;
    for (std::uint8_t s = 1; s <= v && s <= 4; ++s) bits += static_cast<int>(get(m.at.index, s) & 0xFF);
    if (v > 4 || bits > 64) {
      out.push_back(sdo_abort(n, m.at, abort_code::pdo_too_long, true));
      return;
    }
  }
  e.value = v;
  out.push_back(sdo_download_ack(n, m.at));
  // A controlword takes effect on receipt, whatever the path (CiA 402).
  if (m.at.index == 0x6040) apply_controlword(static_cast<std::uint16_t>(v), out);
}

void SimDrive::handle_rpdo(int p, const can::Frame& f, std::vector<can::Frame>& out) {
  // Unpack by the mapping (little-endian, byte-aligned entries).
  const auto map = static_cast<std::uint16_t>(0x1600 + p - 1);
  std::size_t at = 0;
  const std::int64_t count = get(map, 0);
  std::size_t need = 0;
  for (std::uint8_t s = 1; s <= count; ++s) need += (static_cast<std::uint32_t>(get(map, s)) & 0xFF) / 8;
  if (need > f.len) return;  // too short for the mapping: ignored, as drives do
  bool has_controlword = false;
  for (std::uint8_t s = 1; s <= count; ++s) {
    const auto entry = static_cast<std::uint32_t>(get(map, s));
    const std::size_t bytes = (entry & 0xFF) / 8;
    has_controlword = has_controlword || (entry >> 16) == 0x6040;
    std::uint64_t raw = 0;
    for (std::size_t b = 0; b < bytes; ++b) raw |= static_cast<std::uint64_t>(f.data[at + b]) << (8 * b);
    at += bytes;
    Entry& e = od_.at(od_key(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8)));
    std::int64_t v = static_cast<std::int64_t>(raw);
    if (e.is_signed && bytes < 8 && (raw >> (8 * bytes - 1)) & 1u) v -= std::int64_t{1} << (8 * bytes);
    e.value = v;
  }
  if (!has_controlword) return;
  // Synchronous RPDO (transmission type 0..240): the controlword takes effect at the next SYNC;
  // event-driven (254/255): at once.
  if (get(static_cast<std::uint16_t>(0x1400 + p - 1), 2) >= 254) {
    apply_controlword(static_cast<std::uint16_t>(get(0x6040)), out);
  } else {
    rpdo_cw_pending_ = true;
  }
}

void SimDrive::apply_controlword(std::uint16_t cw, std::vector<can::Frame>& out) {
  const State before = state_;
  State next = state_;
  if (!(state_ == State::fault && options_.stuck_fault)) {
    next = can::cia402::transition(state_, cw, controlword_, static_cast<std::int16_t>(get(0x605A)));
  }
  if (options_.ignore_quick_stop && next == State::quick_stop_active && before != State::quick_stop_active)
    next = before;
  if (before == State::quick_stop_active && next != State::quick_stop_active && !qs_halted_) ++quick_stops_cut_short_;
  state_ = next;
  if (state_ != before) cw_history_.push_back(cw);
  controlword_ = cw;
  if (before == State::fault && state_ != State::fault) {
    // Fault reset (transition 15): the errors are gone; say so with the error reset EMCY.
    error_register_ = 0;
    following_error_ = false;
    Emcy e;
    e.node = options_.node;
    e.code = 0x0000;
    e.error_register = 0;
    out.push_back(emcy(e));
  }
  if (state_ == State::operation_enabled && before != State::operation_enabled) servo_.hold();
  if (state_ == State::quick_stop_active && before != State::quick_stop_active) {
    // Transition 11: the ramp starts from the motion at this instant. Option 0 coasts (the drive
    // function is disabled at once: switch on disabled, no ramp).
    qs_halted_ = false;
    qs_entered_ = true;
    qs_velocity_ = servo_.velocity();
    qs_position_ = servo_.position();
    if (get(0x605A) == 0) {
      state_ = State::switch_on_disabled;
      servo_.hold();
    }
  }
  publish();
}

void SimDrive::handle_sync(std::vector<can::Frame>& out) {
  ++syncs_;
  // A controlword from a synchronous RPDO since the last SYNC takes effect now.
  if (rpdo_cw_pending_) {
    rpdo_cw_pending_ = false;
    apply_controlword(static_cast<std::uint16_t>(get(0x6040)), out);
  }
  const double dt = static_cast<double>(get(0x60C2, 1)) * std::pow(10.0, static_cast<double>(get(0x60C2, 2)));  // [s]
  if (state_ == State::quick_stop_active && qs_entered_) {
    // The first step after entry continues the motion; the ramp runs from the next SYNC on.
    qs_entered_ = false;
    qs_position_ += qs_velocity_ * dt;
    servo_.command(qs_position_, qs_velocity_);
  } else if (state_ == State::quick_stop_active) {
    quick_stop_step(dt);
  } else if (state_ == State::operation_enabled) {
    const double lo = static_cast<double>(get(0x607D, 1));
    const double hi = static_cast<double>(get(0x607D, 2));
    const double target = std::clamp(static_cast<double>(get(0x607A)), lo, hi);
    const double vff = static_cast<double>(get(0x60B1)) / counts_per_rad();
    servo_.command(target / counts_per_rad(), vff);
  } else {
    servo_.hold();
  }
  servo_.step(dt);
  set(0x6064, 0, std::llround(servo_.measured_position() * counts_per_rad()));
  set(0x606C, 0, std::llround(servo_.measured_velocity() * counts_per_rad()));
  const std::int64_t window = get(0x6065);
  if (window > 0 && state_ == State::operation_enabled && std::llabs(get(0x607A) - get(0x6064)) > window) {
    following_error_ = true;
    enter_fault(0x8611, out);
  }
  publish();
  sync_deadline_ns_ = state_ == State::operation_enabled && options_.sync_timeout_ms > 0
                          ? now_ns_ + std::int64_t{options_.sync_timeout_ms} * 1'000'000
                          : std::numeric_limits<std::int64_t>::max();
  // Synchronous TPDOs: type 0 when the data changed, 1..240 every n-th SYNC.
  for (int p = 1; p <= 2; ++p) {
    if (!tpdo_enabled(p)) continue;
    const auto i = static_cast<std::size_t>(p - 1);
    const std::int64_t type = get(static_cast<std::uint16_t>(0x1800 + p - 1), 2);
    if (type == 0) {
      const can::Frame f = build_tpdo(p);
      if (!tpdo_sent_[i] || f.len != tpdo_last_[i].len || f.data != tpdo_last_[i].data) send_tpdo(p, out);
    } else if (type <= 240 && ++tpdo_syncs_[i] >= type) {
      tpdo_syncs_[i] = 0;
      send_tpdo(p, out);
    }
  }
}

void SimDrive::quick_stop_step(double dt) {
  if (qs_halted_) {
    servo_.command(qs_position_, 0.0);
    return;
  }
  if (qs_velocity_ == 0.0) {
    // At rest since the last step: the ramp has ended. Options 1..4 leave for switch on disabled
    // by themselves; 5..8 stay in quick stop active, halted (statusword bit 10).
    qs_halted_ = true;
    ++quick_stops_completed_;
    const std::int64_t option = get(0x605A);
    if (option >= 1 && option <= 4) {
      state_ = State::switch_on_disabled;
      servo_.hold();
    } else {
      servo_.command(qs_position_, 0.0);
    }
    return;
  }
  // Constant deceleration toward 0; trapezoidal position update (exact for a constant ramp).
  const double dv = static_cast<double>(get(0x6085)) / counts_per_rad() * dt;  // [rad/s] per step
  const double v = qs_velocity_;
  const double v_new = v > 0.0 ? std::max(v - dv, 0.0) : std::min(v + dv, 0.0);
  qs_position_ += 0.5 * (v + v_new) * dt;
  qs_velocity_ = v_new;
  servo_.command(qs_position_, v_new);
}

bool SimDrive::tpdo_enabled(int p) const {
  return (get(static_cast<std::uint16_t>(0x1800 + p - 1), 1) & 0x80000000LL) == 0;
}

can::Frame SimDrive::build_tpdo(int p) const {
  const auto comm = static_cast<std::uint16_t>(0x1800 + p - 1);
  const auto map = static_cast<std::uint16_t>(0x1A00 + p - 1);
  can::Frame f;
  f.id = static_cast<std::uint32_t>(get(comm, 1) & 0x7FF);
  std::size_t at = 0;
  for (std::uint8_t s = 1; s <= get(map, 0); ++s) {
    const auto entry = static_cast<std::uint32_t>(get(map, s));
    const std::size_t bytes = (entry & 0xFF) / 8;
    const auto raw =
        static_cast<std::uint64_t>(get(static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8)));
    for (std::size_t b = 0; b < bytes && at < 8; ++b) f.data[at++] = static_cast<std::uint8_t>(raw >> (8 * b));
  }
  f.len = static_cast<std::uint8_t>(at);
  return f;
}

void SimDrive::send_tpdo(int p, std::vector<can::Frame>& out) {
  if (!tpdo_enabled(p)) return;
  const auto i = static_cast<std::size_t>(p - 1);
  tpdo_last_[i] = build_tpdo(p);
  tpdo_sent_[i] = true;
  tpdo_last_ns_[i] = now_ns_;
  out.push_back(tpdo_last_[i]);
}

void SimDrive::send_event_tpdos(std::vector<can::Frame>& out) {
  if (nmt_ != NmtState::operational || silent_) return;
  for (int p = 1; p <= 2; ++p) {
    if (!tpdo_enabled(p)) continue;
    const auto comm = static_cast<std::uint16_t>(0x1800 + p - 1);
    if (get(comm, 2) < 254) continue;
    const auto i = static_cast<std::size_t>(p - 1);
    const std::int64_t inhibit_ns = get(comm, 3) * 100'000;
    const std::int64_t timer_ms = get(comm, 5);
    const can::Frame f = build_tpdo(p);
    const bool changed = !tpdo_sent_[i] || f.len != tpdo_last_[i].len || f.data != tpdo_last_[i].data;
    const bool inhibited = tpdo_sent_[i] && now_ns_ < tpdo_last_ns_[i] + inhibit_ns;
    const bool timer_due = timer_ms > 0 && (!tpdo_sent_[i] || now_ns_ >= tpdo_last_ns_[i] + timer_ms * 1'000'000);
    if ((changed && !inhibited) || timer_due) send_tpdo(p, out);
  }
}

}  // namespace rotrax::sim
