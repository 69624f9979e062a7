// CLI tests of `rotrax plan` and `rotrax check`: run the built binary on job files written here.
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/cli.hpp"

namespace {

using rotrax::test::Result;
using rotrax::test::run_rotrax;
using rotrax::test::slurp;

using ::testing::HasSubstr;
using ::testing::StartsWith;

class CliPlan : public rotrax::test::CliDirTest {
 protected:
};

// Waypoint 1 is given with a negative sign on purpose: the output must stay sign continuous.
constexpr const char* kJob = R"(trajectory:
  method: bezier
  rate_hz: 10
  euler: ZYX
  limits: {max_angular_velocity: 2.0, max_angular_acceleration: 8.0}
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 1.5, quat: [-0.9, -0.2, -0.3, -0.1]}
    - {t: 3.0, rotvec: [0, 0, 1.2]}
mount:
  joints:
    - {name: pan,  axis: z, min: -3.0, max: 3.0, max_velocity: 4.0}
    - {name: tilt, axis: y, min: -1.2, max: 1.2, max_velocity: 4.0, sign: -1, offset: 0.0}
)";

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string l;
  while (std::getline(ss, l)) out.push_back(l);
  return out;
}

std::vector<double> numbers(const std::string& line) {
  std::vector<double> v;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) v.push_back(std::stod(cell));
  return v;
}

TEST_F(CliPlan, plan_writes_the_header_and_one_row_per_tick_ending_on_the_duration) {
  const Result r = run("plan '" + write("job.yaml", kJob) + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = lines(r.out);
  ASSERT_EQ(rows.size(), 1u + 31u);
  EXPECT_EQ(rows[0], "t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,e1,e2,e3,gimbal_lock,pan_pos,pan_vel,tilt_pos,tilt_vel");
  std::vector<double> prev;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto v = numbers(rows[k]);
    ASSERT_EQ(v.size(), 19u) << rows[k];
    EXPECT_EQ(v[0], static_cast<double>(k - 1) / 10.0);  // 17 digits round-trip exactly
    EXPECT_NEAR(v[1] * v[1] + v[2] * v[2] + v[3] * v[3] + v[4] * v[4], 1.0, 1e-14);
    if (!prev.empty()) {
      EXPECT_GE(v[1] * prev[1] + v[2] * prev[2] + v[3] * prev[3] + v[4] * prev[4], 0.0) << k;
    }
    prev = v;
  }
  EXPECT_EQ(prev[0], 3.0);
  // Last row: rotvec [0, 0, 1.2] (up to the sign, continuous from q0 = +identity).
  EXPECT_NEAR(std::abs(prev[1]), std::cos(0.6), 1e-15);
  EXPECT_NEAR(std::abs(prev[4]), std::sin(0.6), 1e-15);
}

TEST_F(CliPlan, rate_at_and_out_options) {
  const std::string job = write("job.yaml", kJob);
  Result r = run("plan '" + job + "' --rate 4");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.out).size(), 1u + 13u);
  r = run("plan '" + job + "' --at '" + write("times.txt", "0.5\n# camera frames\n1.25\n2.999\n") + "' --out '" +
          (dir_ / "sp.csv").string() + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "");
  const auto rows = lines(slurp(dir_ / "sp.csv"));
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(numbers(rows[2])[0], 1.25);
  EXPECT_EQ(numbers(rows[3])[0], 2.999);
}

TEST_F(CliPlan, bad_config_is_an_error_first_exit_2_and_nothing_written) {
  std::string bad = kJob;
  bad.replace(bad.find("rate_hz"), 7, "rate_hx");
  const std::string out = (dir_ / "never.csv").string();
  const Result r = run("plan '" + write("job.yaml", bad) + "' --out '" + out + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("job.yaml:3:3: trajectory.rate_hx: unknown key"));
  EXPECT_THAT(r.err, HasSubstr("did you mean 'rate_hz'?"));
  EXPECT_EQ(r.out, "");
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST_F(CliPlan, plan_errors_exit_2_with_the_waypoint_position) {
  std::string bad = kJob;
  bad.replace(bad.find("t: 3.0"), 6, "t: 1.0");
  Result r = run("plan '" + write("job.yaml", bad) + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("job.yaml:9:7: waypoint 2: times must be strictly increasing"));
  EXPECT_EQ(r.out, "");
  // 180 degrees apart.
  bad = kJob;
  bad.replace(bad.find("rotvec: [0, 0, 1.2]"), 19, "quat: [0.3, -0.9, 0, -0.9]");
  r = run("plan '" + write("job.yaml", bad) + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("180 degrees apart"));
}

TEST_F(CliPlan, joint_limit_violation_is_refused_before_any_output) {
  std::string bad = kJob;
  bad.replace(bad.find("max: 3.0"), 8, "max: 0.5");
  const Result r = run("plan '" + write("job.yaml", bad) + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("joint 'pan' would leave its limits"));
  EXPECT_THAT(r.err, HasSubstr("at t = 3 s is above max 0.5 rad"));
  EXPECT_EQ(r.out, "");
}

TEST_F(CliPlan, bad_times_file_names_line_and_column) {
  const Result r = run("plan '" + write("job.yaml", kJob) + "' --at '" + write("t.txt", "0.5\n1.0 x\n") + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("t.txt:2:"));
  EXPECT_EQ(r.out, "");
}

// method c2 everywhere bezier is: plan (the same columns, --jerk appends jx,jy,jz last) and check
// (the peak jerk against limits.max_angular_jerk); bezier's check says its jerk is unbounded.
TEST_F(CliPlan, c2_plans_and_checks_with_its_jerk) {
  std::string job = kJob;
  ASSERT_NE(job.find("method: bezier"), std::string::npos);
  job.replace(job.find("method: bezier"), 14, "method: c2\n  ends: rest");
  const std::string path = write("c2.yaml", job);
  Result r = run("plan '" + path + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  auto rows = lines(r.out);
  EXPECT_EQ(rows[0], "t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,e1,e2,e3,gimbal_lock,pan_pos,pan_vel,tilt_pos,tilt_vel");
  EXPECT_EQ(numbers(rows[1]).size(), 19u);
  r = run("plan '" + path + "' --jerk");
  ASSERT_EQ(r.status, 0) << r.err;
  rows = lines(r.out);
  EXPECT_EQ(rows[0], "t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,e1,e2,e3,gimbal_lock,pan_pos,pan_vel,tilt_pos,tilt_vel,jx,jy,jz");
  double peak = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const auto v = numbers(rows[k]);
    ASSERT_EQ(v.size(), 22u);
    peak = std::max(peak, std::hypot(v[19], v[20], v[21]));
  }
  EXPECT_GT(peak, 0.0);
  r = run("check '" + path + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("method: c2"));
  EXPECT_THAT(r.out, HasSubstr("peak angular jerk: "));
  EXPECT_THAT(r.out, HasSubstr("rad/s^2, angular jerk "));  // the certified line
  EXPECT_THAT(r.out, HasSubstr("(ends: rest)"));
  r = run("check '" + write("job.yaml", kJob) + "'");
  EXPECT_THAT(r.out, HasSubstr("peak angular jerk: unbounded"));
}

TEST_F(CliPlan, check_prints_the_summary) {
  const Result r = run("check '" + write("job.yaml", kJob) + "'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("segments 2"));
  EXPECT_THAT(r.out, HasSubstr("duration: 3 s, rate 10 Hz, 31 ticks"));
  EXPECT_THAT(r.out, HasSubstr("peak angular velocity: "));
  EXPECT_THAT(r.out, HasSubstr("(limit 2 rad/s, margin "));
  EXPECT_THAT(r.out, HasSubstr("peak angular acceleration: "));
  EXPECT_THAT(r.out, HasSubstr("angular velocity at the start: "));
  EXPECT_THAT(r.out, HasSubstr("  pan: range ["));
  EXPECT_THAT(r.out, HasSubstr("closest to gimbal lock"));
  EXPECT_THAT(r.out, HasSubstr("pan-tilt residual"));
  EXPECT_THAT(r.out, HasSubstr("result: ok"));
}

TEST_F(CliPlan, check_refuses_given_times_that_break_a_limit) {
  std::string fast = kJob;
  fast.replace(fast.find("max_angular_velocity: 2.0"), 25, "max_angular_velocity: 0.1");
  const Result r = run("check '" + write("job.yaml", fast) + "'");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("peak angular velocity"));
  EXPECT_THAT(r.err, HasSubstr("exceeds limits.max_angular_velocity = 0.1 rad/s"));
}

TEST_F(CliPlan, example_configs_check_and_plan) {
  for (const char* name : {"plan_example.yaml", "plan_amc_example.yaml"}) {
    const std::string path = std::string(ROTRAX_SOURCE_DIR) + "/config/" + name;
    Result r = run("check '" + path + "'");
    EXPECT_EQ(r.status, 0) << name << r.err;
    EXPECT_THAT(r.out, HasSubstr("result: ok"));
    r = run("plan '" + path + "' --rate 50");
    EXPECT_EQ(r.status, 0) << name << r.err;
    EXPECT_GT(lines(r.out).size(), 10u);
  }
}

}  // namespace
