#include "rotrax/can/cia402.hpp"

namespace rotrax::can::cia402 {

std::string_view to_string(State s) noexcept {
  switch (s) {
    case State::not_ready_to_switch_on: return "not ready to switch on";
    case State::switch_on_disabled: return "switch on disabled";
    case State::ready_to_switch_on: return "ready to switch on";
    case State::switched_on: return "switched on";
    case State::operation_enabled: return "operation enabled";
    case State::quick_stop_active: return "quick stop active";
    case State::fault_reaction_active: return "fault reaction active";
    case State::fault: return "fault";
  }
  return "unknown";
}

State decode(std::uint16_t sw) noexcept {
  // States with the quick-stop bit (5) free use mask 0x4F, the others 0x6F.
  switch (sw & 0x4F) {
    case 0x00: return State::not_ready_to_switch_on;
    case 0x40: return State::switch_on_disabled;
    case 0x0F: return State::fault_reaction_active;
    case 0x08: return State::fault;
    default: break;
  }
  switch (sw & 0x6F) {
    case 0x21: return State::ready_to_switch_on;
    case 0x23: return State::switched_on;
    case 0x27: return State::operation_enabled;
    case 0x07: return State::quick_stop_active;
    default: return State::not_ready_to_switch_on;  // a combination the table does not define
  }
}

std::uint16_t encode(State s) noexcept {
  switch (s) {
    case State::not_ready_to_switch_on: return 0x0000;
    case State::switch_on_disabled: return 0x0040;
    case State::ready_to_switch_on: return 0x0021;
    case State::switched_on: return 0x0023;
    case State::operation_enabled: return 0x0027;
    case State::quick_stop_active: return 0x0007;
    case State::fault_reaction_active: return 0x000F;
    case State::fault: return 0x0008;
  }
  return 0x0000;
}

std::uint16_t next_enable_command(State s, std::uint16_t previous) noexcept {
  switch (s) {
    case State::fault:
      // 0x0080 only right after a cycle with bit 7 clear (0x0000), so the drive sees the 0->1 edge.
      return previous == kDisableVoltage ? kFaultReset : kDisableVoltage;
    case State::switch_on_disabled: return kShutdown;
    case State::ready_to_switch_on: return kSwitchOn;
    case State::switched_on:
    case State::operation_enabled: return kEnableOperation;
    case State::not_ready_to_switch_on:
    case State::fault_reaction_active:
    case State::quick_stop_active: return kDisableVoltage;
  }
  return kDisableVoltage;
}

State transition(State s, std::uint16_t cw, std::uint16_t previous, std::int16_t quick_stop_option) noexcept {
  // Command decoding, CiA 402 command table (x = don't care): bits 7,3,2,1,0. Fault reset is the
  // 0->1 edge of bit 7; every other command has bit 7 clear.
  const bool fault_reset_edge = (cw & 0x80) != 0 && (previous == kNoCommand || (previous & 0x80) == 0);
  const bool disable_voltage = (cw & 0x82) == 0x00;  // 0 x x 0 x   transitions 7, 9, 10, 12
  const bool quick_stop = (cw & 0x86) == 0x02;       // 0 x 0 1 x   transitions 7, 10, 11
  const bool shutdown = (cw & 0x87) == 0x06;         // 0 x 1 1 0   transitions 2, 6, 8
  const bool switch_on = (cw & 0x8F) == 0x07;        // 0 0 1 1 1   transition 3; 5 (disable operation)
  const bool enable = (cw & 0x8F) == 0x0F;           // 0 1 1 1 1   transitions 3+4, 4, 16
  switch (s) {
    case State::fault: return fault_reset_edge ? State::switch_on_disabled : State::fault;  // 15
    case State::fault_reaction_active: return State::fault;                                 // 14 (by itself)
    case State::not_ready_to_switch_on: return State::switch_on_disabled;                   // 1 (by itself)
    case State::switch_on_disabled: return shutdown ? State::ready_to_switch_on : s;        // 2
    case State::ready_to_switch_on:
      if (enable) return State::operation_enabled;                          // 3 + 4 in one command
      if (switch_on) return State::switched_on;                             // 3
      if (disable_voltage || quick_stop) return State::switch_on_disabled;  // 7
      return s;
    case State::switched_on:
      if (enable) return State::operation_enabled;                          // 4
      if (shutdown) return State::ready_to_switch_on;                       // 6
      if (disable_voltage || quick_stop) return State::switch_on_disabled;  // 10
      return s;
    case State::operation_enabled:
      if (quick_stop) return State::quick_stop_active;        // 11
      if (switch_on) return State::switched_on;               // 5
      if (shutdown) return State::ready_to_switch_on;         // 8
      if (disable_voltage) return State::switch_on_disabled;  // 9
      return s;
    case State::quick_stop_active:
      if (disable_voltage) return State::switch_on_disabled;  // 12
      // 16: back to operation enabled, only where the drive holds in quick stop (0x605A = 5..8).
      if (enable && quick_stop_option >= 5 && quick_stop_option <= 8) return State::operation_enabled;
      return s;
  }
  return s;
}

}  // namespace rotrax::can::cia402
