// The controlled stop of the CAN backend (issue 10 item 1): after the quick-stop command SYNC and
// RPDOs go on until each drive reports quick stop active and then the end of its ramp, and only
// then disable voltage. On the in-process bus with simulated drives whose ramps take many cycles.
//
// Timeline at 1 kHz, a drive moving at ~1 rad/s, quick-stop deceleration 20 rad/s^2:
//   cycle 0        stop(): RPDO1 quick stop + SYNC -> the drive enters quick stop active
//   cycles 1..~50  deactivate(): RPDO1 quick stop + SYNC; the drive ramps its velocity to 0
//   cycle ~51      the drive reports the end (option 2: switch on disabled by itself;
//                  option 5: quick stop active with statusword bit 10)
//   then           disable voltage, NMT pre-operational
// Before the fix disable voltage went out on cycle 1 and cut every ramp short.
#include <cmath>
#include <string>

#include "can_fixture.hpp"
#include "rotrax/can/canopen.hpp"

namespace rotrax::can::test {
namespace {

double counter(const CanBackend& b, const std::string& name) {
  for (const auto& [k, v] : b.counters()) {
    if (k == name) return v;
  }
  return -1.0;
}

class QuickStopTest : public CanBusTest {
 protected:
  // One drive enabled and moving at `speed` [rad/s] after 300 cycles of a ramp.
  std::unique_ptr<CanBackend> moving(sim::SimDriveOptions o, double speed = 1.0,
                                     CanConfig c = config_for({joint("j", 3)})) {
    add_drive(3, 0.0, o);
    c.velocity_feedback = true;  // TPDO2: the drive's own 0x606C, to see that it moves
    auto b = make_backend(c, {c.joints.at(0).name});
    b->activate();
    hal::Feedback fb;
    for (int k = 0; k < 300; ++k) {
      Setpoint sp;
      sp.joint_count = 1;
      sp.joint_pos[0] = speed * k * kPeriod;
      sp.joint_vel[0] = speed;
      EXPECT_EQ(cycle(*b, sp, fb), hal::Status::ok) << b->fault_message();
    }
    EXPECT_GT(std::abs(fb.velocity[0]), 0.5 * speed);  // really moving when the stop comes
    return b;
  }
  sim::SimDrive& drive() { return drives.at(0)->drive(); }
};

sim::SimDriveOptions ramp(double deceleration, std::int16_t option = 2) {
  sim::SimDriveOptions o;
  o.quick_stop_deceleration = deceleration;
  o.quick_stop_option = option;
  return o;
}

TEST_F(QuickStopTest, disable_voltage_waits_until_the_drive_has_ramped_down_and_left_quick_stop_by_itself) {
  auto b = moving(ramp(20.0, 2));
  b->stop();
  b->deactivate();
  EXPECT_EQ(drive().quick_stops_completed(), 1u);
  EXPECT_EQ(drive().quick_stops_cut_short(), 0u);
  EXPECT_EQ(drive().state(), cia402::State::switch_on_disabled);
  // The last command that moved the drive's state was the quick stop: it left quick stop active by
  // itself at the end of its ramp, not on disable voltage.
  ASSERT_FALSE(drive().controlword_history().empty());
  EXPECT_EQ(drive().controlword_history().back(), cia402::kQuickStop);
  EXPECT_EQ(b->fault(), CanFault::none) << b->fault_message();
  // ~1 rad/s at 20 rad/s^2 is ~50 cycles of 1 ms: the backend kept cycling that long.
  EXPECT_GE(counter(*b, "can_quick_stop_cycles"), 40.0);
  EXPECT_EQ(counter(*b, "can_quick_stop_unconfirmed"), 0.0);
  EXPECT_EQ(drive().nmt_state(), canopen::NmtState::pre_operational);
}

TEST_F(QuickStopTest, a_drive_that_holds_in_quick_stop_is_released_by_disable_voltage_once_halted) {
  auto b = moving(ramp(20.0, 6));
  b->stop();
  b->deactivate();
  EXPECT_EQ(drive().quick_stops_completed(), 1u);
  EXPECT_EQ(drive().quick_stops_cut_short(), 0u);
  // Option 6 stays in quick stop active: disable voltage (transition 12) took it out, after the halt.
  EXPECT_EQ(drive().state(), cia402::State::switch_on_disabled);
  EXPECT_EQ(drive().controlword_history().back(), cia402::kDisableVoltage);
  EXPECT_EQ(b->fault(), CanFault::none) << b->fault_message();
  EXPECT_GE(counter(*b, "can_quick_stop_cycles"), 40.0);
}

TEST_F(QuickStopTest, sync_and_rpdos_keep_going_during_the_ramp) {
  auto b = moving(ramp(20.0, 2));
  const std::uint64_t syncs_before = drive().syncs();
  b->stop();
  b->deactivate();
  // One SYNC per cycle of the ramp (the drive steps its ramp at SYNC).
  EXPECT_GE(drive().syncs() - syncs_before, 40u);
  EXPECT_EQ(drive().last_controlword(), cia402::kDisableVoltage);
}

TEST_F(QuickStopTest, a_drive_that_never_reports_quick_stop_active_is_a_named_fault_and_still_disabled) {
  sim::SimDriveOptions o = ramp(20.0, 2);
  o.ignore_quick_stop = true;
  CanConfig c = config_for({joint("pan", 3)});
  c.quick_stop_timeout_s = 0.05;
  auto b = moving(o, 1.0, c);
  b->stop();
  b->deactivate();
  EXPECT_EQ(b->fault(), CanFault::quick_stop_timeout);
  EXPECT_EQ(to_string(b->fault()), "quick stop not confirmed");
  EXPECT_NE(b->fault_message().find("node 3 (joint 'pan'): quick stop not confirmed within 0.05 s"), std::string::npos)
      << b->fault_message();
  EXPECT_NE(b->fault_message().find("operation enabled"), std::string::npos) << b->fault_message();
  EXPECT_EQ(b->last_error(), b->fault_message());
  EXPECT_EQ(counter(*b, "can_quick_stop_unconfirmed"), 1.0);
  // Waited the timeout (50 cycles), no longer, then disabled it anyway.
  EXPECT_GE(counter(*b, "can_quick_stop_cycles"), 50.0);
  EXPECT_LE(counter(*b, "can_quick_stop_cycles"), 52.0);
  EXPECT_EQ(drive().state(), cia402::State::switch_on_disabled);
}

TEST_F(QuickStopTest, a_ramp_longer_than_the_timeout_is_a_named_fault_naming_quick_stop_active) {
  CanConfig c = config_for({joint("pan", 3)});
  c.quick_stop_timeout_s = 0.02;
  auto b = moving(ramp(1.0, 2), 1.0, c);  // ~1 s of ramp against a 20 ms timeout
  b->stop();
  b->deactivate();
  EXPECT_EQ(b->fault(), CanFault::quick_stop_timeout);
  EXPECT_NE(b->fault_message().find("quick stop active"), std::string::npos) << b->fault_message();
  EXPECT_EQ(drive().quick_stops_cut_short(), 1u);
}

TEST_F(QuickStopTest, drives_at_rest_confirm_within_a_few_cycles) {
  add_drive(3);
  add_drive(4);
  auto b = make_backend(config_for({joint("a", 3), joint("b", 4)}), {"a", "b"});
  b->activate();
  b->deactivate();
  for (const auto& d : drives) {
    EXPECT_EQ(d->drive().quick_stops_completed(), 1u);
    EXPECT_EQ(d->drive().state(), cia402::State::switch_on_disabled);
  }
  EXPECT_LE(counter(*b, "can_quick_stop_cycles"), 3.0);
  EXPECT_EQ(b->fault(), CanFault::none) << b->fault_message();
}

TEST(CanQuickStopConfig, the_timeout_is_bounded) {
  CanConfig c = config_for({joint("j", 3)});
  for (double bad : {0.0, -1.0, 60.5, std::nan(""), HUGE_VAL}) {
    c.quick_stop_timeout_s = bad;
    try {
      validate(c);
      ADD_FAILURE() << bad << " accepted";
    } catch (const CanError& e) {
      EXPECT_NE(std::string(e.what()).find("quick_stop_timeout_s must be in (0, 60] s"), std::string::npos) << e.what();
    }
  }
  c.quick_stop_timeout_s = 60.0;
  EXPECT_NO_THROW(validate(c));
}

}  // namespace
}  // namespace rotrax::can::test
