// load_job(): the trajectory and mount sections, and the messages for bad job files
// (file:line:column, key, what was expected; "did you mean" for typos).
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "rotrax/config/job.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

class JobFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::path(::testing::TempDir()) / ("rotrax_job_" + std::to_string(::getpid()) + "_" +
                                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto p = dir_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p;
  }
  // The ConfigError message of loading `text`, or "loaded".
  std::string error(const std::string& text) {
    const auto p = write("job.yaml", text);
    try {
      (void)load_job(p);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "loaded";
  }
  std::string file() const { return (dir_ / "job.yaml").string(); }

  std::filesystem::path dir_;
};

constexpr const char* kGood = R"(trajectory:
  method: slerp
  rate_hz: 250
  euler: xyz
  limits: {max_angular_velocity: 2.0, max_angular_acceleration: 8.0, enforce: stretch}
  waypoints:
    - {t: 0.0, quat: [2, 0, 0, 0]}
    - {t: 1.5, euler: {seq: xyz, angles: [10, 20, 30], degrees: true}}
    - {t: 3.0, rotvec: [0, 0, 1.2]}
mount:
  joints:
    - {name: pan,  axis: z, min: -3.0, max: 3.0, max_velocity: 4.0}
    - {name: tilt, axis: y, min: -1.2, max: 1.2, max_velocity: 4.0, sign: -1, offset: 0.25}
)";

TEST_F(JobFile, the_issue_example_loads_every_field) {
  const JobConfig job = load_job(write("job.yaml", kGood));
  EXPECT_EQ(job.plan.method, Method::slerp);
  EXPECT_EQ(job.rate_hz, 250.0);
  EXPECT_EQ(job.euler, (EulerConvention{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Static}));
  EXPECT_EQ(job.plan.limits.max_angular_velocity, 2.0);
  EXPECT_EQ(job.plan.limits.max_angular_acceleration, 8.0);
  EXPECT_EQ(job.plan.limits.enforce, Limits::Enforce::stretch);
  ASSERT_EQ(job.plan.waypoints.size(), 3u);
  EXPECT_EQ(*job.plan.waypoints[1].t, 1.5);
  EXPECT_LT(angular_distance(job.plan.waypoints[0].q, Eigen::Quaterniond::Identity()), 1e-15);  // normalized
  const double d = std::numbers::pi / 180.0;
  const Eigen::Quaterniond e = Eigen::AngleAxisd(30 * d, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(20 * d, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(10 * d, Eigen::Vector3d::UnitX());
  EXPECT_LT(angular_distance(job.plan.waypoints[1].q, e), 1e-14);
  EXPECT_LT(
      angular_distance(job.plan.waypoints[2].q, Eigen::Quaterniond(Eigen::AngleAxisd(1.2, Eigen::Vector3d::UnitZ()))),
      1e-15);
  EXPECT_THAT(job.plan.waypoints[1].origin, StartsWith(file() + ":8:"));
  ASSERT_TRUE(job.mount.has_value());
  ASSERT_EQ(job.mount->joints.size(), 2u);
  EXPECT_EQ(job.mount->joints[1].name, "tilt");
  EXPECT_EQ(job.mount->joints[1].axis, Axis::Y);
  EXPECT_EQ(job.mount->joints[1].sign, -1.0);
  EXPECT_EQ(job.mount->joints[1].offset, 0.25);
  EXPECT_EQ(job.mount->joints[0].max_velocity, 4.0);
  EXPECT_EQ(job.stream, hal::CommandKind::joints);
  EXPECT_EQ(job.backend_type, "sim");
}

TEST_F(JobFile, defaults_apply_when_keys_are_absent) {
  const JobConfig job = load_job(write("job.yaml",
                                       "trajectory:\n  waypoints:\n    - {quat: [1, 0, 0, 0]}\n"
                                       "    - {rotvec: [0.1, 0, 0]}\n"));
  EXPECT_EQ(job.plan.method, Method::bezier);
  EXPECT_EQ(job.rate_hz, 1000.0);
  EXPECT_EQ(job.euler, EulerConvention{});
  EXPECT_FALSE(job.plan.waypoints[0].t.has_value());
  EXPECT_FALSE(job.mount.has_value());
  EXPECT_EQ(job.stream, hal::CommandKind::euler);
}

TEST_F(JobFile, yaml_syntax_error_names_file_line_and_column) {
  EXPECT_THAT(error("trajectory:\n  method: [bezier\n  rate_hz: 3\n"), StartsWith(file() + ":"));
  EXPECT_THAT(error("trajectory:\n  method: [bezier\n  rate_hz: 3\n"), HasSubstr("YAML syntax error"));
}

TEST_F(JobFile, unknown_key_suggests_the_closest_one) {
  const std::string msg = error(std::string(kGood).replace(std::string(kGood).find("rate_hz"), 7, "rate_hx"));
  EXPECT_THAT(msg, StartsWith(file() + ":3:3: trajectory.rate_hx: unknown key"));
  EXPECT_THAT(msg, HasSubstr("did you mean 'rate_hz'?"));
  EXPECT_THAT(error("trajectroy:\n  method: bezier\n"), HasSubstr("did you mean 'trajectory'?"));
  EXPECT_THAT(error(std::string(kGood) + "  foo: 1\n"), HasSubstr("mount.foo: unknown key"));
}

TEST_F(JobFile, non_finite_numbers_are_refused) {
  std::string text = kGood;
  text.replace(text.find("[2, 0, 0, 0]"), 12, "[.nan, 0, 0, 0]");
  EXPECT_THAT(error(text), HasSubstr(":7:"));
  EXPECT_THAT(error(text), HasSubstr("expected a finite number, got '.nan'"));
  EXPECT_THAT(error("trajectory:\n  rate_hz: .inf\n  waypoints: []\n"),
              HasSubstr("trajectory.rate_hz: expected a finite number"));
}

TEST_F(JobFile, wrong_types_say_what_was_expected_and_what_was_found) {
  EXPECT_THAT(error("trajectory:\n  rate_hz: fast\n  waypoints: []\n"),
              HasSubstr(":2:12: trajectory.rate_hz: expected a number, got 'fast'"));
  EXPECT_THAT(error("trajectory:\n  rate_hz: -5\n  waypoints: []\n"), HasSubstr("expected a value > 0, got -5"));
  EXPECT_THAT(error("trajectory: 3\n"), HasSubstr("trajectory: expected a mapping, got '3'"));
  EXPECT_THAT(error("mount: {}\n"), HasSubstr("trajectory: required key is missing"));
}

TEST_F(JobFile, zero_quaternion_is_refused) {
  std::string text = kGood;
  text.replace(text.find("[2, 0, 0, 0]"), 12, "[0, 0, 0, 0]");
  EXPECT_THAT(error(text), HasSubstr(":7:22: trajectory.waypoints[0].quat: expected a non-zero quaternion"));
}

TEST_F(JobFile, waypoint_list_problems_are_refused) {
  EXPECT_THAT(error("trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0]}\n"),
              HasSubstr("expected at least 2 waypoints, got 1"));
  EXPECT_THAT(error("trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0]}\n    - {rotvec: [0, 0, 1]}\n"),
              HasSubstr("either every waypoint has a time t or none has"));
  EXPECT_THAT(error("trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0], rotvec: [0, 0, 1]}\n"),
              HasSubstr("expected exactly one of quat, euler, rotvec, got several"));
  EXPECT_THAT(error("trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0]}\n"),
              HasSubstr("expected 4 numbers, got 3"));
}

TEST_F(JobFile, ends_selects_the_bezier_end_rule) {
  const std::string waypoints = "  waypoints:\n    - {quat: [1, 0, 0, 0]}\n    - {rotvec: [0.1, 0, 0]}\n";
  EXPECT_EQ(load_job(write("job.yaml", "trajectory:\n" + waypoints)).plan.ends, Ends::lecture);
  EXPECT_EQ(load_job(write("job.yaml", "trajectory:\n  ends: lecture\n" + waypoints)).plan.ends, Ends::lecture);
  EXPECT_EQ(load_job(write("job.yaml", "trajectory:\n  ends: rest\n" + waypoints)).plan.ends, Ends::rest);
  EXPECT_THAT(error("trajectory:\n  ends: still\n" + waypoints),
              HasSubstr(":2:9: trajectory.ends: expected lecture, rest, natural or scipy, got 'still'"));
  EXPECT_THAT(error("trajectory:\n  method: slerp\n  ends: rest\n" + waypoints),
              HasSubstr(":3:9: trajectory.ends: rest needs method: bezier"));
  EXPECT_THAT(error("trajectory:\n  end: rest\n" + waypoints), HasSubstr("did you mean 'ends'"));
}

TEST_F(JobFile, method_c2_takes_its_end_rules_and_the_jerk_limit) {
  const std::string waypoints = "  waypoints:\n    - {quat: [1, 0, 0, 0]}\n    - {rotvec: [0.1, 0, 0]}\n";
  const JobConfig c2 = load_job(write("job.yaml", "trajectory:\n  method: c2\n  ends: natural\n" + waypoints));
  EXPECT_EQ(c2.plan.method, Method::c2);
  EXPECT_EQ(c2.plan.ends, Ends::natural);
  EXPECT_EQ(load_job(write("job.yaml", "trajectory:\n  method: c2\n  ends: scipy\n" + waypoints)).plan.ends,
            Ends::scipy);
  EXPECT_EQ(load_job(write("job.yaml", "trajectory:\n  method: c2\n  ends: rest\n" + waypoints)).plan.ends, Ends::rest);
  const JobConfig j = load_job(
      write("job.yaml",
            "trajectory:\n  method: c2\n  limits: {max_angular_velocity: 2, max_angular_jerk: 40}\n" + waypoints));
  EXPECT_EQ(j.plan.limits.max_angular_jerk, 40.0);
  EXPECT_THAT(error("trajectory:\n  ends: natural\n" + waypoints),
              HasSubstr(":2:9: trajectory.ends: 'natural' needs method: c2"));
  EXPECT_THAT(error("trajectory:\n  method: bezier\n  ends: scipy\n" + waypoints),
              HasSubstr("trajectory.ends: 'scipy' needs method: c2"));
  EXPECT_THAT(error("trajectory:\n  limits: {max_angular_jerk: 40}\n" + waypoints),
              HasSubstr("trajectory.limits.max_angular_jerk: needs method: c2 (bezier is not C2"));
  EXPECT_THAT(error("trajectory:\n  method: slerp\n  limits:\n    max_angular_jerk: 40\n" + waypoints),
              HasSubstr(":4:23: trajectory.limits.max_angular_jerk: needs method: c2 (slerp is not C2"));
  EXPECT_THAT(error("trajectory:\n  method: c2\n  limits: {max_angular_jerk: -1}\n" + waypoints),
              HasSubstr("trajectory.limits.max_angular_jerk"));
}

TEST_F(JobFile, unknown_method_and_convention_are_refused) {
  std::string text = kGood;
  text.replace(text.find("method: slerp"), 13, "method: spline");
  EXPECT_THAT(error(text), HasSubstr(":2:11: trajectory.method: expected bezier, slerp or c2, got 'spline'"));
  text = kGood;
  text.replace(text.find("euler: xyz"), 10, "euler: xyy");
  EXPECT_THAT(error(text), HasSubstr("trajectory.euler: expected an Euler convention"));
  text = kGood;
  text.replace(text.find("seq: xyz"), 8, "seq: abc");
  EXPECT_THAT(error(text), HasSubstr("trajectory.waypoints[1].euler.seq"));
}

TEST_F(JobFile, mount_problems_are_refused) {
  std::string text = kGood;
  text.replace(text.find("axis: y"), 7, "axis: z");
  EXPECT_THAT(error(text), HasSubstr("mount.joints[1].axis: expected an axis different from the previous joint's"));
  text = kGood;
  text.replace(text.find("sign: -1"), 8, "sign: 2");
  EXPECT_THAT(error(text), HasSubstr("mount.joints[1].sign: expected 1 or -1, got 2"));
  text = kGood;
  text.replace(text.find("axis: y"), 7, "axis: w");
  EXPECT_THAT(error(text), HasSubstr("expected x, y or z, got 'w'"));
  text = kGood;
  text.replace(text.find("name: tilt"), 10, "name: pan");
  EXPECT_THAT(error(text), HasSubstr("duplicate joint name 'pan'"));
}

TEST_F(JobFile, joint_max_acceleration_is_optional_positive_and_bounded) {
  EXPECT_EQ(load_job(write("job.yaml", kGood)).mount->joints[0].max_acceleration, 0.0);  // absent: no limit
  std::string text = kGood;
  text.replace(text.find("max_velocity: 4.0, sign"), 17, "max_velocity: 4.0, max_acceleration: 12.5");
  const JobConfig job = load_job(write("job.yaml", text));
  EXPECT_EQ(job.mount->joints[1].max_acceleration, 12.5);
  EXPECT_EQ(job.mount->joints[0].max_acceleration, 0.0);
  ASSERT_TRUE(job.plan.mount);  // the planner's timing sees the joints' limits
  EXPECT_EQ(job.plan.mount->joints[1].max_acceleration, 12.5);
  for (const char* bad : {"-1", "0", "1e9", "fast"}) {
    std::string t = kGood;
    t.replace(t.find("max_velocity: 4.0, sign"), 17, std::string("max_velocity: 4.0, max_acceleration: ") + bad);
    const std::string e = error(t);
    EXPECT_THAT(e, HasSubstr(file() + ":")) << bad;
    EXPECT_THAT(e, HasSubstr("mount.joints[1].max_acceleration")) << bad;
  }
  std::string t = kGood;
  t.replace(t.find("max_velocity: 4.0, sign"), 17, "max_velocity: 4.0, max_acceleration: 1e9");
  EXPECT_THAT(error(t), HasSubstr("1e+05"));  // the bound is named
}

TEST_F(JobFile, waypoints_file_resolves_against_the_config_folder) {
  write("data/wp.csv", "t,qw,qx,qy,qz\n0,1,0,0,0\n# comment\n1.5, 0, 1, 0, 0\n");
  const JobConfig job = load_job(write("job.yaml", "trajectory:\n  waypoints_file: data/wp.csv\n"));
  ASSERT_EQ(job.plan.waypoints.size(), 2u);
  EXPECT_EQ(*job.plan.waypoints[1].t, 1.5);
  EXPECT_EQ(job.plan.waypoints[1].q.x(), 1.0);
  EXPECT_THAT(job.plan.waypoints[1].origin, HasSubstr("wp.csv:4"));
  write("data/bad.csv", "0,1,0,0,0\n1,1,0,x,0\n");
  const std::string msg = error("trajectory:\n  waypoints_file: data/bad.csv\n");
  EXPECT_THAT(msg, HasSubstr("bad.csv:2:7: expected a finite number, got 'x'"));
  EXPECT_THAT(error("trajectory:\n  waypoints_file: data/none.csv\n"), HasSubstr("cannot open"));
}

// Found by fuzz_waypoints_csv: a row "0,1,0,0,01e308" passed the zero check (norm() overflowed to
// inf) and became the zero quaternion (every component / inf). (1e308, 1, 0, 0) normalises to
// (1, 1e-308, 0, 0) ~ w = 1, and (0, 1, 0, 1e308) to z = 1 (w,x,y,z, as in the file).
TEST_F(JobFile, a_waypoint_with_huge_components_normalises_instead_of_becoming_zero) {
  write("data/huge.csv", "0,1,0,0,0\n1,1e308,1,0,0\n2,0,1,0,01e308\n");
  const JobConfig job = load_job(write("job.yaml", "trajectory:\n  waypoints_file: data/huge.csv\n"));
  ASSERT_EQ(job.plan.waypoints.size(), 3u);
  for (const Waypoint& w : job.plan.waypoints) {
    EXPECT_NEAR(w.q.norm(), 1.0, 1e-15) << w.origin;
    EXPECT_TRUE(w.q.coeffs().allFinite()) << w.origin;
  }
  EXPECT_NEAR(job.plan.waypoints[1].q.w(), 1.0, 1e-15);
  EXPECT_NEAR(job.plan.waypoints[2].q.z(), 1.0, 1e-15);
  const JobConfig inline_job = load_job(
      write("inline.yaml",
            "trajectory:\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0]}\n    - {t: 1, quat: [1e308, 1e308, 0, 0]}\n"));
  EXPECT_NEAR(inline_job.plan.waypoints[1].q.w(), std::sqrt(0.5), 1e-15);
}

TEST_F(JobFile, waypoints_amc_reads_the_root_bone) {
  const std::string amc = std::string(ROTRAX_TEST_DATA_DIR) + "/mocap/131_04-dance.amc";
  const JobConfig job = load_job(write("job.yaml", "trajectory:\n  waypoints_amc: {file: " + amc +
                                                       ", bone: root, every: 21, fps: 120, first: 441, count: 8}\n"));
  ASSERT_EQ(job.plan.waypoints.size(), 8u);
  EXPECT_DOUBLE_EQ(*job.plan.waypoints[1].t, 21.0 / 120.0);
  EXPECT_THAT(error("trajectory:\n  waypoints_amc: {file: " + amc + ", bone: nose}\n"), HasSubstr("waypoints"));
  EXPECT_THAT(error("trajectory:\n  waypoints_amc: {file: " + amc + ", evry: 3}\n"),
              HasSubstr("did you mean 'every'?"));
}

}  // namespace
}  // namespace rotrax
