// The `backend: {type: can}` section of a job file: the documented examples load with the values
// they state, and each kind of mistake is reported with file:line:column and the key.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/job_file.hpp"
#include "rotrax/can/can_backend.hpp"
#include "rotrax/config/job.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;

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

class CanSection : public rotrax::test::JobFileTest {
 protected:
  CanSection() : JobFileTest("can_config", kHead) {}
  static const can::CanConfig& config(const JobConfig& job, std::unique_ptr<hal::Backend>& keep) {
    keep = job.make_backend();
    const auto* b = dynamic_cast<const can::CanBackend*>(keep.get());
    if (b == nullptr) throw std::runtime_error("not a CanBackend");
    return b->config();
  }
};

constexpr const char* kJoints = R"(  interface: vcan0
  joints:
    - {name: pan, node: 3}
    - {name: tilt, node: 4}
)";

TEST_F(CanSection, the_cia402_example_loads_with_its_values) {
  const JobConfig job = load_job(std::filesystem::path(ROTRAX_SOURCE_DIR) / "config" / "can_cia402_pan_tilt.yaml");
  EXPECT_EQ(job.backend_type, "can");
  std::unique_ptr<hal::Backend> keep;
  const can::CanConfig& c = config(job, keep);
  EXPECT_EQ(keep->type(), "can");
  EXPECT_EQ(c.interface, "vcan0");
  EXPECT_EQ(c.profile, can::CanProfile::cia402);
  ASSERT_EQ(c.joints.size(), 2u);
  EXPECT_EQ(c.joints[0].name, "pan");
  EXPECT_EQ(c.joints[0].node, 3);
  EXPECT_EQ(c.joints[1].node, 4);
  EXPECT_DOUBLE_EQ(c.joints[0].scale.counts_per_rev, 4096.0);
  ASSERT_TRUE(c.joints[0].min_angle);
  EXPECT_DOUBLE_EQ(*c.joints[0].max_angle, 2.967);
  EXPECT_FALSE(c.joints[1].min_angle);
  EXPECT_DOUBLE_EQ(c.bus_load_ceiling, 0.7);
  EXPECT_DOUBLE_EQ(c.heartbeat_timeout_s, 0.35);
  EXPECT_DOUBLE_EQ(c.quick_stop_timeout_s, 2.0);
}

TEST_F(CanSection, the_raw_example_loads_with_its_frame_layout) {
  const JobConfig job = load_job(std::filesystem::path(ROTRAX_SOURCE_DIR) / "config" / "can_raw_gimbal.yaml");
  std::unique_ptr<hal::Backend> keep;
  const can::CanConfig& c = config(job, keep);
  EXPECT_EQ(c.profile, can::CanProfile::raw);
  EXPECT_EQ(c.raw_command.id, 0x120u);
  EXPECT_TRUE(c.raw_command.big_endian);
  EXPECT_EQ(c.raw_command.len, 6);
  EXPECT_EQ(c.raw_command.count, 3);
  EXPECT_DOUBLE_EQ(c.raw_command.fields[1].scale, 100.0 * 180.0 / std::numbers::pi);  // 100 per degree, in per radian
  ASSERT_TRUE(c.raw_feedback);
  EXPECT_EQ(c.raw_feedback->id, 0x121u);
  EXPECT_EQ(c.joints[1].scale.sign, -1.0);
}

TEST_F(CanSection, defaults_fill_what_is_not_given) {
  const JobConfig job = load_job(write(kJoints));
  std::unique_ptr<hal::Backend> keep;
  const can::CanConfig& c = config(job, keep);
  EXPECT_DOUBLE_EQ(c.bitrate, 1e6);
  EXPECT_DOUBLE_EQ(c.heartbeat_period_s, 0.1);
  EXPECT_DOUBLE_EQ(c.heartbeat_timeout_s, 0.35);
  EXPECT_TRUE(c.log_path.empty());
  EXPECT_DOUBLE_EQ(c.joints[0].scale.gear_ratio, 1.0);
  EXPECT_DOUBLE_EQ(c.quick_stop_timeout_s, can::CanConfig{}.quick_stop_timeout_s);
}

TEST_F(CanSection, the_quick_stop_timeout_is_read_and_bounded_at_its_line) {
  const JobConfig job = load_job(write(std::string(kJoints) + "  quick_stop_timeout_s: 0.75\n"));
  std::unique_ptr<hal::Backend> keep;
  EXPECT_DOUBLE_EQ(config(job, keep).quick_stop_timeout_s, 0.75);
  EXPECT_THAT(error_of(std::string(kJoints) + "  quick_stop_timeout_s: 61\n"), HasSubstr(":17:"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  quick_stop_timeout_s: 61\n"),
              HasSubstr("backend.quick_stop_timeout_s: expected at most 60 s"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  quick_stop_timeout_s: 0\n"),
              HasSubstr("backend.quick_stop_timeout_s"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  quick_stop_timeout_s: .nan\n"),
              HasSubstr("backend.quick_stop_timeout_s"));
}

TEST_F(CanSection, a_timeout_that_would_overflow_nanoseconds_is_refused_with_its_key_and_bound) {
  EXPECT_THAT(error_of(std::string(kJoints) + "  sdo_timeout_s: 1e300\n"),
              HasSubstr("backend.sdo_timeout_s: expected a value in [0, 60] s"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  enable_timeout_s: 1e20\n"),
              HasSubstr("backend.enable_timeout_s: expected a value in [0, 60] s"));
}

TEST_F(CanSection, a_missing_interface_key_is_named) {
  EXPECT_THAT(error_of("  joints:\n    - {name: pan, node: 3}\n"), HasSubstr("backend.interface"));
}

TEST_F(CanSection, node_ids_out_of_range_or_twice_are_refused_at_their_line) {
  EXPECT_THAT(error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 128}\n    - {name: tilt, node: 4}\n"),
              HasSubstr(":15:"));
  EXPECT_THAT(error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 128}\n    - {name: tilt, node: 4}\n"),
              HasSubstr("backend.joints[0].node: expected an integer in 1..127, got 128"));
  EXPECT_THAT(error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 3}\n    - {name: tilt, node: 3}\n"),
              HasSubstr("backend.joints[1].node: node id used by two joints"));
}

TEST_F(CanSection, a_typo_gets_a_did_you_mean) {
  EXPECT_THAT(error_of(std::string(kJoints) + "  heartbeat_period: 0.1\n"), HasSubstr("heartbeat_period_s"));
  EXPECT_THAT(error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 3, count_per_rev: 10}\n    - {name: "
                       "tilt, node: 4}\n"),
              HasSubstr("counts_per_rev"));
}

TEST_F(CanSection, bad_values_say_what_was_expected) {
  EXPECT_THAT(error_of(std::string(kJoints) + "  profile: canopen\n"),
              HasSubstr("expected cia402 or raw, got 'canopen'"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  bus_load_ceiling: 70\n"), HasSubstr("expected a fraction in (0, 1]"));
  EXPECT_THAT(
      error_of("  interface: vcan0\n  joints:\n    - {name: pan, node: 3, sign: 2}\n    - {name: tilt, node: 4}\n"),
      HasSubstr("expected 1 or -1"));
  EXPECT_THAT(
      error_of(
          "  interface: vcan0\n  joints:\n    - {name: pan, node: 3, limits: [1, -1]}\n    - {name: tilt, node: 4}\n"),
      HasSubstr("min < max"));
  EXPECT_THAT(error_of(std::string(kJoints) + "  heartbeat_period_s: 0.5\n  heartbeat_timeout_s: 0.2\n"),
              HasSubstr("heartbeat_timeout must exceed heartbeat_period"));
}

TEST_F(CanSection, raw_keys_belong_to_the_raw_profile_only) {
  EXPECT_THAT(error_of(std::string(kJoints) + "  raw: {}\n"), HasSubstr("is for profile: raw"));
  const std::string raw_head = "  interface: can0\n  profile: raw\n  joints:\n    - {name: pan}\n    - {name: tilt}\n";
  EXPECT_THAT(error_of(raw_head + "  raw:\n    command: {id: 0x120, fields: [{offset: 0, size: 2, scale: 1}]}\n"),
              HasSubstr("expected one field per joint (2), got 1"));
  EXPECT_THAT(
      error_of(raw_head + "  raw:\n    command: {id: 0x120, length: 2, fields: [{offset: 0, size: 2, scale: 1}, "
                          "{offset: 1, size: 2, scale: 1}]}\n"),
      HasSubstr("raw field 1"));
  EXPECT_THAT(
      error_of(raw_head + "  raw:\n    command: {id: 0x800, fields: [{offset: 0, scale: 1}, {offset: 2, scale: 1}]}\n"),
      HasSubstr("expected an integer in 0..2047"));
  EXPECT_THAT(
      error_of("  interface: can0\n  profile: raw\n  joints:\n    - {name: pan, gear_ratio: 2}\n    - {name: tilt}\n"),
      HasSubstr("backend.joints[0].gear_ratio: is for profile: cia402"));
  EXPECT_EQ(
      error_of(raw_head + "  raw:\n    command: {id: 0x120, fields: [{offset: 0, scale: 1}, {offset: 2, scale: 1}]}\n"),
      "no error");
}

}  // namespace
}  // namespace rotrax
