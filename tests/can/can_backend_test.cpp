// CanBackend against simulated CiA 402 drives on the in-process bus: bring-up, streaming, stop.
#include <cmath>

#include "can_fixture.hpp"

namespace rotrax::can::testing {
namespace {

TEST_F(CanBusTest, bring_up_enables_every_drive_and_holds_the_measured_position) {
  add_drive(3, 0.5);
  add_drive(4, -1.25);
  auto b = make_backend(config_for({joint("pan", 3), joint("tilt", 4)}), {"pan", "tilt"});
  b->activate();
  for (const auto& d : drives) {
    EXPECT_EQ(d->drive().state(), cia402::State::operation_enabled);
    // 0x607A was set to the measured 0x6064 before enabling: no jump.
    EXPECT_EQ(d->drive().target_counts(), d->drive().position_counts());
  }
  hal::Feedback fb;
  Setpoint hold;
  hold.joint_count = 2;
  ASSERT_EQ(cycle(*b, hold, fb), hal::Status::ok) << b->fault_message();
  EXPECT_NEAR(fb.position[0], 0.5, 2 * M_PI / 4096);
  EXPECT_NEAR(fb.position[1], -1.25, 2 * M_PI / 4096);
  b->deactivate();
  EXPECT_FALSE(any_enabled());
}

}  // namespace
}  // namespace rotrax::can::testing
