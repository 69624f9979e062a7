// can::validate is the one validation of the CAN section: the loader does not repeat its rules,
// it finds the key validate names (CanConfigError::key) again, so that a rule only validate has
// still names the file's line and key.
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/job_file.hpp"
#include "rotrax/can/can_backend.hpp"
#include "rotrax/config/job.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

// Lines: 1 trajectory .. 10 backend, 11 type, 12 stream, 13 interface, 14 joints, 15-16 the joints.
constexpr const char* kHead = R"(trajectory:
  rate_hz: 100
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 1.0, quat: [1, 0, 0, 0]}
mount:
  joints:
    - {name: pan, axis: z}
    - {name: tilt, axis: y}
backend:
  type: can
  stream: joints
)";

class CanValidateLines : public rotrax::test::JobFileTest {
 protected:
  CanValidateLines() : JobFileTest("can_validate_lines", kHead) {}
};

TEST_F(CanValidateLines, a_heartbeat_timeout_below_the_period_is_named_at_its_own_line) {
  const std::string e = error_of(
      "  interface: vcan0\n  joints:\n    - {name: pan, node: 3}\n    - {name: tilt, node: 4}\n"
      "  heartbeat_period_s: 0.5\n  heartbeat_timeout_s: 0.2\n");
  EXPECT_THAT(e, HasSubstr(":18:")) << e;  // the heartbeat_timeout_s line, not the backend's (10)
  EXPECT_THAT(e, HasSubstr("backend.heartbeat_timeout_s: heartbeat_timeout must exceed heartbeat_period")) << e;
}

TEST_F(CanValidateLines, a_joint_named_twice_is_named_at_the_second_name) {
  const std::string e =
      error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 3}\n    - {name: pan, node: 4}\n");
  EXPECT_THAT(e, HasSubstr(":16:")) << e;
  EXPECT_THAT(e, HasSubstr("backend.joints[1].name: joint named twice")) << e;
}

TEST_F(CanValidateLines, limits_that_overflow_int32_counts_are_named_at_the_joint_limits) {
  const std::string e = error_of(
      "  interface: vcan0\n  joints:\n    - {name: pan, node: 3}\n"
      "    - {name: tilt, node: 4, counts_per_rev: 1e10, limits: [-3, 3]}\n");
  EXPECT_THAT(e, HasSubstr(":16:")) << e;
  EXPECT_THAT(e, HasSubstr("backend.joints[1].limits: joint 'tilt': limits [-3, 3] rad would be")) << e;
}

TEST_F(CanValidateLines, validate_names_the_key_for_callers_that_build_a_config_in_code) {
  can::CanConfig c;
  c.interface = "vcan0";
  c.joints.push_back({"pan", 3, {}, {}, {}});
  c.joints.push_back({"tilt", 3, {}, {}, {}});
  try {
    can::validate(c);
    FAIL() << "expected an error";
  } catch (const can::CanConfigError& e) {
    EXPECT_EQ(e.key(), "joints[1].node");
    EXPECT_EQ(e.expected(), "node id used by two joints");
    EXPECT_THAT(e.what(), HasSubstr("CAN backend: joint 'tilt': node id 3 used by two joints"));
  }
}

}  // namespace
}  // namespace rotrax
