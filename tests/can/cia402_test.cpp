// CiA 402 state machine: statusword decoding (masks of CiA 402 table 30), the master's enable
// sequence and the drive's transitions.
#include "rotrax/can/cia402.hpp"

#include <array>
#include <vector>

#include <gtest/gtest.h>

namespace rotrax::can::cia402 {
namespace {

TEST(Cia402, statusword_decodes_with_the_table_masks) {
  EXPECT_EQ(decode(0x0040), State::switch_on_disabled);
  EXPECT_EQ(decode(0x0021), State::ready_to_switch_on);
  EXPECT_EQ(decode(0x0023), State::switched_on);
  EXPECT_EQ(decode(0x0027), State::operation_enabled);
  EXPECT_EQ(decode(0x0007), State::quick_stop_active);
  EXPECT_EQ(decode(0x0008), State::fault);
  EXPECT_EQ(decode(0x000F), State::fault_reaction_active);
  EXPECT_EQ(decode(0x0000), State::not_ready_to_switch_on);
  // Bits outside the mask (remote, target reached, following error, warning) do not change it.
  EXPECT_EQ(decode(0x0027 | kRemoteBit | kTargetReachedBit | kFollowingErrorBit | kWarningBit),
            State::operation_enabled);
  // Fault with the quick-stop bit set is still fault (mask 0x4F).
  EXPECT_EQ(decode(0x0028), State::fault);
  for (State s : {State::switch_on_disabled, State::ready_to_switch_on, State::switched_on, State::operation_enabled,
                  State::quick_stop_active, State::fault, State::fault_reaction_active}) {
    EXPECT_EQ(decode(encode(s)), s) << to_string(s);
  }
}

// Walks a drive (transition) with the master's commands (next_enable_command), one SYNC each.
std::vector<std::uint16_t> walk(State start, int cycles, State& end) {
  std::vector<std::uint16_t> sent;
  State s = start;
  std::uint16_t master_prev = kNoCommand;
  std::uint16_t drive_prev = kNoCommand;
  for (int i = 0; i < cycles && !(s == State::operation_enabled && master_prev == kEnableOperation); ++i) {
    const std::uint16_t cw = next_enable_command(s, master_prev);
    sent.push_back(cw);
    s = transition(s, cw, drive_prev);
    drive_prev = cw;
    master_prev = cw;
  }
  end = s;
  return sent;
}

TEST(Cia402, enable_sequence_from_switch_on_disabled_is_shutdown_switch_on_enable) {
  State end{};
  const auto sent = walk(State::switch_on_disabled, 10, end);
  EXPECT_EQ(end, State::operation_enabled);
  EXPECT_EQ(sent, (std::vector<std::uint16_t>{kShutdown, kSwitchOn, kEnableOperation}));
}

TEST(Cia402, fault_reset_sends_bit_7_clear_first_then_the_rising_edge) {
  State end{};
  const auto sent = walk(State::fault, 10, end);
  EXPECT_EQ(end, State::operation_enabled);
  EXPECT_EQ(sent, (std::vector<std::uint16_t>{kDisableVoltage, kFaultReset, kShutdown, kSwitchOn, kEnableOperation}));
}

TEST(Cia402, fault_reset_held_high_does_not_reset_twice) {
  // The drive resets on the edge only: 0x0080 after 0x0080 leaves a (new) fault in place.
  EXPECT_EQ(transition(State::fault, kFaultReset, kDisableVoltage), State::switch_on_disabled);
  EXPECT_EQ(transition(State::fault, kFaultReset, kFaultReset), State::fault);
}

TEST(Cia402, quick_stop_and_disable_voltage_leave_operation_enabled) {
  EXPECT_EQ(transition(State::operation_enabled, kQuickStop, kEnableOperation), State::quick_stop_active);
  EXPECT_EQ(transition(State::quick_stop_active, kDisableVoltage, kQuickStop), State::switch_on_disabled);
  EXPECT_EQ(transition(State::operation_enabled, kDisableVoltage, kEnableOperation), State::switch_on_disabled);
  EXPECT_EQ(transition(State::operation_enabled, kShutdown, kEnableOperation), State::ready_to_switch_on);
  EXPECT_EQ(transition(State::operation_enabled, kSwitchOn, kEnableOperation), State::switched_on);
  // Enable operation cannot skip switch on.
  EXPECT_EQ(transition(State::switch_on_disabled, kEnableOperation, kNoCommand), State::switch_on_disabled);
}

TEST(Cia402, master_leaves_quick_stop_through_disable_voltage) {
  State end{};
  const auto sent = walk(State::quick_stop_active, 10, end);
  EXPECT_EQ(end, State::operation_enabled);
  EXPECT_EQ(sent.front(), kDisableVoltage);
}

// Every row of the CiA 402 command table against every state (issue 10 item 6). Each expected
// state comes from the table's transition numbers: shutdown 2/6/8, switch on 3 (and 5, disable
// operation, from operation enabled), switch on + enable operation 3+4/4/16, disable voltage
// 7/9/10/12, quick stop 7/10/11, fault reset 15; a command a state has no transition for leaves it.
// Not ready to switch on (1) and fault reaction active (14) move on by themselves.
TEST(Cia402, every_command_table_row_against_every_state) {
  using S = State;
  constexpr std::uint16_t kFaultResetEdge = kFaultReset;  // sent after a word with bit 7 clear
  struct Row {
    const char* command;
    std::uint16_t cw;
    std::uint16_t previous;
    // not ready, switch on disabled, ready, switched on, enabled, quick stop (option 2), fault reaction, fault
    std::array<S, 8> expected;
  };
  const std::array<S, 8> states = {
      S::not_ready_to_switch_on, S::switch_on_disabled, S::ready_to_switch_on,    S::switched_on,
      S::operation_enabled,      S::quick_stop_active,  S::fault_reaction_active, S::fault};
  const Row rows[] = {
      {"shutdown 0x06",
       kShutdown,
       kNoCommand,
       {S::switch_on_disabled, S::ready_to_switch_on, S::ready_to_switch_on, S::ready_to_switch_on,
        S::ready_to_switch_on, S::quick_stop_active, S::fault, S::fault}},
      {"shutdown 0x0E (bit 3 free)",
       0x000E,
       kNoCommand,
       {S::switch_on_disabled, S::ready_to_switch_on, S::ready_to_switch_on, S::ready_to_switch_on,
        S::ready_to_switch_on, S::quick_stop_active, S::fault, S::fault}},
      {"switch on 0x07",
       kSwitchOn,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::switched_on, S::switched_on, S::switched_on,
        S::quick_stop_active, S::fault, S::fault}},
      {"switch on + enable operation 0x0F",
       kEnableOperation,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::operation_enabled, S::operation_enabled, S::operation_enabled,
        S::quick_stop_active, S::fault, S::fault}},
      {"disable voltage 0x00",
       kDisableVoltage,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled,
        S::switch_on_disabled, S::switch_on_disabled, S::fault, S::fault}},
      {"disable voltage 0x0D (bits 0, 2, 3 free)",
       0x000D,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled,
        S::switch_on_disabled, S::switch_on_disabled, S::fault, S::fault}},
      {"quick stop 0x02",
       kQuickStop,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled,
        S::quick_stop_active, S::quick_stop_active, S::fault, S::fault}},
      {"quick stop 0x0B (bits 0, 3 free)",
       0x000B,
       kNoCommand,
       {S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled, S::switch_on_disabled,
        S::quick_stop_active, S::quick_stop_active, S::fault, S::fault}},
      {"fault reset, rising edge",
       kFaultResetEdge,
       kDisableVoltage,
       {S::switch_on_disabled, S::switch_on_disabled, S::ready_to_switch_on, S::switched_on, S::operation_enabled,
        S::quick_stop_active, S::fault, S::switch_on_disabled}},
      {"fault reset held (no edge)",
       kFaultReset,
       kFaultReset,
       {S::switch_on_disabled, S::switch_on_disabled, S::ready_to_switch_on, S::switched_on, S::operation_enabled,
        S::quick_stop_active, S::fault, S::fault}},
      {"bit 7 with shutdown bits 0x86 (no command)",
       0x0086,
       kFaultReset,
       {S::switch_on_disabled, S::switch_on_disabled, S::ready_to_switch_on, S::switched_on, S::operation_enabled,
        S::quick_stop_active, S::fault, S::fault}},
  };
  for (const Row& r : rows) {
    for (std::size_t i = 0; i < states.size(); ++i) {
      EXPECT_EQ(transition(states[i], r.cw, r.previous), r.expected[i])
          << r.command << " in " << to_string(states[i]) << ": got "
          << to_string(transition(states[i], r.cw, r.previous));
    }
  }
}

TEST(Cia402, enable_operation_leaves_quick_stop_only_for_the_holding_option_codes) {
  // Transition 16 exists for 0x605A = 5..8 (the drive holds in quick stop active); for 1..4 the
  // drive leaves quick stop by itself, and enable operation does nothing there.
  for (std::int16_t option = 0; option <= 8; ++option) {
    const State expected = option >= 5 ? State::operation_enabled : State::quick_stop_active;
    EXPECT_EQ(transition(State::quick_stop_active, kEnableOperation, kQuickStop, option), expected) << option;
    EXPECT_EQ(transition(State::quick_stop_active, kDisableVoltage, kQuickStop, option), State::switch_on_disabled)
        << option;
  }
}

}  // namespace
}  // namespace rotrax::can::cia402
