// CAN backend faults: detection per cycle (check_faults), latching (kind, drive and numbers only:
// allocation-free, no formatting on the loop thread) and the text, formatted in last_error().
#include "rotrax/can/can_backend.hpp"

#include <cstdio>
#include <string>

#include "can_backend_detail.hpp"
#include "can_profile.hpp"
#include "rotrax/can/cia402.hpp"

namespace rotrax::can {
using canopen::emcy_class;

std::string_view to_string(CanFault f) noexcept {
  switch (f) {
    case CanFault::none: return "none";
    case CanFault::drive_fault: return "drive fault";
    case CanFault::following_error: return "following error";
    case CanFault::emcy: return "emergency message";
    case CanFault::heartbeat_lost: return "heartbeat lost";
    case CanFault::unexpected_boot_up: return "unexpected boot-up";
    case CanFault::nmt_state: return "left NMT operational";
    case CanFault::bus_off: return "bus-off";
    case CanFault::link_down: return "link down";
    case CanFault::quick_stop_timeout: return "quick stop not confirmed";
    case CanFault::target_range: return "target outside the drive's int32 range";
  }
  return "unknown";
}

// Real-time side of a fault: only the kind, the drive and the numbers are stored (no text, no
// allocation); last_error() formats them when asked.
void CanBackend::latch(CanFault f, std::size_t i, std::uint32_t code) noexcept {
  if (fault_ != CanFault::none) return;
  fault_ = f;
  fault_drive_ = i;
  fault_detail_ = code;
  const std::uint8_t node = drives_.empty() ? 0 : drives_[i].joint->node;
  // Feedback::fault_code: node << 24 | fault kind << 16 | EMCY code or statusword.
  fault_code_ = (static_cast<std::uint32_t>(node) << 24) | (static_cast<std::uint32_t>(f) << 16) | (code & 0xFFFF);
}

std::string CanBackend::last_error() const {
  char b[detail::kFaultTextCapacity];
  if (fault_ == CanFault::none) {
    if (dropped_note_ == 0) return {};
    std::snprintf(b, sizeof b, "CAN %s: frames dropped in %d cycles in a row (transmit queue full: ENOBUFS/EAGAIN)",
                  config_.interface.c_str(), dropped_note_);
    return b;
  }
  const std::size_t i = fault_drive_;
  const std::uint32_t code = fault_detail_;
  const unsigned node = drives_.empty() ? 0u : drives_[i].joint->node;
  const char* joint = drives_.empty() ? "" : drives_[i].joint->name.c_str();
  switch (fault_) {
    case CanFault::emcy:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): EMCY 0x%04X (%.*s)", node, joint, code,
                    static_cast<int>(emcy_class(static_cast<std::uint16_t>(code)).size()),
                    emcy_class(static_cast<std::uint16_t>(code)).data());
      break;
    case CanFault::drive_fault:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): left operation enabled: %.*s (statusword 0x%04X)", node, joint,
                    static_cast<int>(cia402::to_string(cia402::decode(static_cast<std::uint16_t>(code))).size()),
                    cia402::to_string(cia402::decode(static_cast<std::uint16_t>(code))).data(), code);
      break;
    case CanFault::following_error:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): following error (statusword 0x%04X bit 13)", node, joint, code);
      break;
    case CanFault::heartbeat_lost:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): heartbeat lost (none for %.3f s)", node, joint,
                    config_.heartbeat_timeout_s);
      break;
    case CanFault::unexpected_boot_up:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): rebooted while running (boot-up message)", node, joint);
      break;
    case CanFault::nmt_state:
      std::snprintf(b, sizeof b, "node %u (joint '%s'): left NMT operational (heartbeat state 0x%02X)", node, joint,
                    code);
      break;
    case CanFault::bus_off: std::snprintf(b, sizeof b, "CAN %s: bus-off", config_.interface.c_str()); break;
    case CanFault::link_down:
      std::snprintf(b, sizeof b, "CAN %s: sending failed (link down?)", config_.interface.c_str());
      break;
    case CanFault::target_range:
      std::snprintf(b, sizeof b,
                    "node %u (joint '%s'): command %g is outside the int32 counts of the drive (0x607A/0x60B1: "
                    "-2147483648..2147483647 at %g counts/rad); not sent (never clamped)",
                    node, joint, fault_value_, drives_[i].joint->scale.counts_per_rad());
      break;
    case CanFault::quick_stop_timeout: {
      const std::string_view st = cia402::to_string(cia402::decode(static_cast<std::uint16_t>(code)));
      std::snprintf(b, sizeof b,
                    "node %u (joint '%s'): quick stop not confirmed within %g s (%.*s, statusword 0x%04X); "
                    "disable voltage sent anyway",
                    node, joint, config_.quick_stop_timeout_s, static_cast<int>(st.size()), st.data(), code);
      break;
    }
    case CanFault::none: b[0] = '\0'; break;
  }
  return b;
}

void CanBackend::check_faults() noexcept {
  if (master_->bus_state() == BusState::bus_off) latch(CanFault::bus_off, 0, 0);
  profile_->check_faults();
}

}  // namespace rotrax::can
