// The control loop driving the CAN backend against simulated CiA 402 drives on the in-process
// bus, on the bus's manual clock (the loop's sleeps move the bus time; nothing waits): a clean run
// completes at the goal and ends with the drives disabled; an EMCY mid-run aborts with its code.
#include <cmath>
#include <numbers>

#include <gmock/gmock.h>

#include "can_fixture.hpp"
#include "rotrax/control/clock.hpp"
#include "rotrax/control/loop.hpp"

namespace rotrax::can::test {
namespace {

using ::testing::HasSubstr;

// The loop's clock is the bus's: sleeping advances the bus (and fires the drives' timers).
class BusClock final : public Clock {
 public:
  explicit BusClock(VirtualBus& bus) : bus_(bus) {}
  [[nodiscard]] std::int64_t now_ns() noexcept override { return bus_.now_ns(); }
  void sleep_until(std::int64_t deadline_ns) noexcept override { bus_.advance_to(deadline_ns); }

 private:
  VirtualBus& bus_;
};

// Two joints from rest to rest: q_i(t) = a_i (1 - cos(pi t / T)) / 2 [rad].
class Swing final : public SetpointSource {
 public:
  [[nodiscard]] double duration() const noexcept override { return 1.0; }
  [[nodiscard]] Setpoint at(double t, const Setpoint*) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.joint_count = 2;
    const double w = std::numbers::pi / duration();
    for (std::size_t i = 0; i < 2; ++i) {
      sp.joint_pos[i] = kAmp[i] * 0.5 * (1.0 - std::cos(w * t));
      sp.joint_vel[i] = kAmp[i] * 0.5 * w * std::sin(w * t);
    }
    return sp;
  }
  static constexpr std::array<double, 2> kAmp{0.3, -0.2};
};

LoopSetup setup() {
  LoopSetup s;
  s.stream = hal::CommandKind::joints;
  s.axis_names = {"pan", "tilt"};
  s.rate_hz = 1.0 / kPeriod;
  s.controller.path_tolerance = per_axis(0.05);
  s.controller.goal_tolerance = per_axis(2e-3);
  return s;
}

class LoopOverCan : public CanBusTest {
 protected:
  std::unique_ptr<CanBackend> backend() {
    add_drive(3);
    add_drive(4);
    return std::make_unique<CanBackend>(config_for({joint("pan", 3, 1 << 16), joint("tilt", 4, 1 << 16)}), factory());
  }
};

TEST_F(LoopOverCan, a_run_completes_at_the_goal_and_ends_with_the_drives_disabled) {
  auto b = backend();
  BusClock clock(bus);
  const Swing plan;
  ControlLoop loop(plan, *b, clock, setup());
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::completed) << r.message;
  EXPECT_EQ(r.stats.overruns, 0u);
  // The last targets the drives got are the plan's end, in counts.
  EXPECT_EQ(drives[0]->drive().target_counts(), std::lround(0.3 * (1 << 16) / (2 * std::numbers::pi)));
  EXPECT_EQ(drives[1]->drive().target_counts(), std::lround(-0.2 * (1 << 16) / (2 * std::numbers::pi)));
  EXPECT_FALSE(any_enabled());
  EXPECT_EQ(drives[0]->drive().nmt_state(), canopen::NmtState::pre_operational);
}

TEST_F(LoopOverCan, an_emcy_mid_run_aborts_with_the_code_in_the_report) {
  auto b = backend();
  // Node 4 reports over-current 300 cycles into the motion.
  struct Trigger final : VirtualNode {
    sim::VirtualSimDrive* drive = nullptr;
    std::uint64_t syncs = 0;
    void on_frame(const Frame& f, VirtualBus&) override {
      if (canopen::is_sync(f) && drive->drive().state() == cia402::State::operation_enabled && ++syncs == 300) {
        drive->inject(sim::DriveFault::emcy);
      }
    }
    [[nodiscard]] std::int64_t next_event_ns() const noexcept override {
      return std::numeric_limits<std::int64_t>::max();
    }
    void on_time(std::int64_t, VirtualBus&) override {}
  } trigger;
  trigger.drive = drives[1].get();
  bus.attach(trigger);
  BusClock clock(bus);
  const Swing plan;
  ControlLoop loop(plan, *b, clock, setup());
  const RunReport r = loop.run();
  bus.detach(trigger);
  EXPECT_EQ(r.outcome, Outcome::aborted);
  EXPECT_EQ(r.reason, StopReason::read_error);
  EXPECT_EQ(r.backend_status, hal::Status::device_fault);
  EXPECT_THAT(r.message, HasSubstr("node 4 (joint 'tilt'): EMCY 0x2310 (current)"));
  EXPECT_FALSE(any_enabled());
}

TEST_F(LoopOverCan, a_missing_drive_refuses_the_run_and_enables_nothing) {
  add_drive(3);
  CanBackend b(config_for({joint("pan", 3), joint("tilt", 9)}), factory());
  BusClock clock(bus);
  const Swing plan;
  ControlLoop loop(plan, b, clock, setup());
  const RunReport r = loop.run();
  EXPECT_EQ(r.outcome, Outcome::refused);
  EXPECT_EQ(r.reason, StopReason::activation_failed);
  EXPECT_THAT(r.message, HasSubstr("node 9 sent no boot-up"));
  EXPECT_FALSE(any_enabled());
}

}  // namespace
}  // namespace rotrax::can::test
