// Hostile numbers (issue 15, classes 1-3 and 8): every count, duration, rate, speed and hold time
// that reaches check, plan or run has a documented bound, checked before anything starts, with a
// message naming the key and the bound; nothing prints ok or exits 0 on a non-finite figure or a
// failed read; check refuses what run's backend would refuse. Each case must end quickly: a test
// that hangs here has found work without bound (ctest's timeout fails it).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "../support/cli.hpp"
#include "rotrax/plan/bounds.hpp"

namespace {

using rotrax::test::Result;
using rotrax::test::run_rotrax;
using ::testing::HasSubstr;
using ::testing::Not;

class Bounds : public rotrax::test::CliDirTest {
 protected:
  // check, plan and run of one job: each must refuse it with exit 2 and `expect` in the message.
  void refused_by_all(const std::string& job, const std::string& expect) {
    const std::string cfg = write("job.yaml", job);
    for (const char* cmd : {"check", "plan", "run --sim-time"}) {
      const Result r = run(std::string(cmd) + " '" + cfg + "'");
      EXPECT_EQ(r.status, 2) << cmd << ": " << r.out << r.err;
      EXPECT_THAT(r.err, HasSubstr(expect)) << cmd;
      EXPECT_THAT(r.out, Not(HasSubstr("result: ok"))) << cmd;
      EXPECT_THAT(r.out, Not(HasSubstr("completed"))) << cmd;
    }
  }
};

std::string job(const std::string& trajectory_extra, const std::string& waypoints, const std::string& rest = "") {
  return "trajectory:\n  method: bezier\n" + trajectory_extra + "  waypoints:\n" + waypoints + rest;
}

constexpr const char* kTwo =
    "    - {t: 0.0, quat: [1, 0, 0, 0]}\n"
    "    - {t: 1.0, rotvec: [0, 0, 0.5]}\n";

constexpr const char* kMount =
    "mount:\n  joints:\n    - {name: pan, axis: z, min: -2.7, max: 2.7}\n"
    "    - {name: tilt, axis: y, min: -1.2, max: 1.2}\n";

TEST_F(Bounds, a_control_rate_above_the_bound_is_refused_naming_the_key_and_the_bound) {
  refused_by_all(job("  rate_hz: 1e9\n", kTwo), "trajectory.rate_hz: expected a value in [1, 10000] Hz");
}

TEST_F(Bounds, a_waypoint_time_of_1e12_s_is_refused_naming_its_key) {
  refused_by_all(job("", "    - {t: 0.0, quat: [1, 0, 0, 0]}\n    - {t: 1e12, rotvec: [0, 0, 0.5]}\n"),
                 "trajectory.waypoints[1].t: expected a value in [-86400, 86400] s");
}

TEST_F(Bounds, a_1e300_s_segment_is_refused_before_anything_runs) {
  refused_by_all(job("", "    - {t: 0.0, quat: [1, 0, 0, 0]}\n    - {t: 1e-300, rotvec: [0, 0, 0.5]}\n"),
                 "below the shortest segment 0.001 s");
}

TEST_F(Bounds, a_segment_faster_than_the_angular_velocity_bound_is_refused) {
  // 3 rad in 10 ms: about 300 rad/s (and more at the bezier's peak).
  refused_by_all(job("", "    - {t: 0.0, quat: [1, 0, 0, 0]}\n    - {t: 0.01, rotvec: [0, 0, 3.0]}\n"),
                 "is above the bound 100 rad/s");
}

TEST_F(Bounds, more_ticks_than_the_bound_are_refused_naming_the_rate) {
  // 86400 s at 10 kHz: 8.64e8 ticks, above 1e8.
  refused_by_all(
      job("  rate_hz: 10000\n", "    - {t: 0.0, quat: [1, 0, 0, 0]}\n    - {t: 86400, rotvec: [0, 0, 0.5]}\n"),
      "trajectory.rate_hz: 10000 Hz over the plan's 86400 s is 8.64e+08 ticks, above the bound 1e+08");
}

TEST_F(Bounds, a_plan_longer_than_a_day_from_tiny_limits_is_refused) {
  // 30 segments of 3 rad at 0.001 rad/s: at least 90 000 s.
  std::string wps;
  for (int i = 0; i <= 30; ++i) wps += i % 2 ? "    - {rotvec: [0, 0, 3.0]}\n" : "    - {quat: [1, 0, 0, 0]}\n";
  refused_by_all("trajectory:\n  limits: {max_angular_velocity: 0.001}\n  waypoints:\n" + wps,
                 "above the bound 86400 s");
}

TEST_F(Bounds, limits_outside_their_bounds_are_refused) {
  refused_by_all(job("  limits: {max_angular_velocity: 1e300}\n", kTwo),
                 "trajectory.limits.max_angular_velocity: expected a value in [0.001, 100] rad/s");
  // config/plan_example.yaml says so: absent = no limit, 0 is refused (it said "0 = no limit").
  refused_by_all(job("  limits: {max_angular_velocity: 0}\n", kTwo),
                 "trajectory.limits.max_angular_velocity: expected a value > 0, got 0");
  refused_by_all(job("  limits: {max_angular_acceleration: 1e-300}\n", kTwo),
                 "trajectory.limits.max_angular_acceleration: expected a value in [0.001, 1e+05] rad/s^2");
}

TEST_F(Bounds, stop_deceleration_hold_time_and_goal_time_have_bounds) {
  refused_by_all(job("", kTwo, "controller:\n  stop: {deceleration: 1e-6}\n"),
                 "controller.stop.deceleration: expected a value in [0.1, 1e+05] rad/s^2");
  refused_by_all(job("", kTwo, "controller:\n  stop: {hold_time: 1e9}\n"),
                 "controller.stop.hold_time: expected a value in [0, 60] s");
  refused_by_all(job("", kTwo, "controller:\n  goal_time: 1e9\n"),
                 "controller.goal_time: expected a value in [0, 600] s");
}

TEST_F(Bounds, backend_timeouts_have_a_bound) {
  refused_by_all(job("", kTwo,
                     "backend:\n  type: modbus\n  stream: euler\n  transport: tcp\n  host: 127.0.0.1\n"
                     "  response_timeout_s: 1e12\n"),
                 "backend.response_timeout_s: expected a value in [0, 60] s");
}

TEST_F(Bounds, run_speed_outside_its_bound_is_refused_before_anything_is_enabled) {
  const std::string cfg = write("job.yaml", job("", kTwo));
  // 1e-17 overflowed the cycle count (a cast of 5e20 to uint64) and reported "completed".
  for (const char* speed : {"1e-17", "1e-300", "0.0009", "11", "nan", "inf"}) {
    const Result r = run("run --sim-time --speed " + std::string(speed) + " '" + cfg + "'");
    EXPECT_EQ(r.status, 2) << speed << ": " << r.out << r.err;
    EXPECT_THAT(r.err, HasSubstr("--speed")) << speed;
    EXPECT_THAT(r.out, Not(HasSubstr("completed"))) << speed;
    if (std::string(speed) != "nan" && std::string(speed) != "inf") {  // CLI11 may refuse these itself
      EXPECT_THAT(r.err, HasSubstr("--speed: expected a factor in [0.001, 10]")) << speed;
    }
  }
  // The bound itself runs, to completion.
  const Result ok = run("run --sim-time --speed 10 '" + cfg + "'");
  EXPECT_EQ(ok.status, 0) << ok.out << ok.err;
}

TEST_F(Bounds, the_documented_examples_pass_check) {
  for (const char* example : {"plan_example.yaml", "gimbal_pan_tilt.yaml"}) {
    const Result r = run(std::string("check '") + ROTRAX_SOURCE_DIR + "/config/" + example + "'");
    EXPECT_EQ(r.status, 0) << example << ": " << r.err;
  }
}

TEST_F(Bounds, plan_rate_outside_its_bound_is_refused) {
  const std::string cfg = write("job.yaml", job("", kTwo));
  for (const char* rate : {"1e9", "0.5", "1e-300"}) {
    const Result r = run("plan --rate " + std::string(rate) + " '" + cfg + "'");
    EXPECT_EQ(r.status, 2) << rate;
    EXPECT_THAT(r.err, HasSubstr("--rate: expected a rate in [1, 10000] Hz")) << rate;
    EXPECT_TRUE(r.out.empty()) << rate;
  }
}

TEST_F(Bounds, jobs_at_the_bounds_are_accepted) {
  const Result r =
      run("check '" +
          write("job.yaml", job("  rate_hz: 10000\n", kTwo,
                                "controller:\n  goal_time: 600\n  stop: {deceleration: 0.1, hold_time: 60}\n")) +
          "'");
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("result: ok"));
}

TEST_F(Bounds, check_refuses_an_rtu_rate_the_backend_refuses) {
  // 3 axes at 115200 baud carry at most 92 Hz (FC23): run refused 500 Hz at configure(), check said ok.
  const std::string cfg = write(
      "job.yaml", job("  rate_hz: 500\n", "    - {t: 0.0, quat: [1, 0, 0, 0]}\n    - {t: 1.0, rotvec: [0, 0, 0.3]}\n",
                      "mount:\n  joints:\n    - {name: pan, axis: z}\n    - {name: tilt, axis: y}\n"
                      "    - {name: roll, axis: x}\n"
                      "backend:\n  type: modbus\n  stream: joints\n  transport: rtu\n  device: /nonexistent/tty\n"
                      "  baud: 115200\n  write_and_read: true\n"));
  const Result r = run("check '" + cfg + "'");
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("result: refused"));
  EXPECT_THAT(r.err, HasSubstr("cannot carry 500 Hz"));
}

TEST_F(Bounds, check_refuses_a_can_job_over_the_bus_load_ceiling) {
  const std::string cfg =
      write("job.yaml", job("  rate_hz: 1000\n", kTwo,
                            std::string(kMount) +
                                "backend:\n  type: can\n  stream: joints\n  interface: vcan-none\n  profile: cia402\n"
                                "  bitrate: 125000\n  bus_load_ceiling: 0.7\n  joints:\n"
                                "    - {name: pan, node: 3}\n    - {name: tilt, node: 4}\n"));
  const Result r = run("check '" + cfg + "'");
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_THAT(r.out, HasSubstr("result: refused"));
  EXPECT_THAT(r.err, HasSubstr("exceeds the ceiling 70.0 %"));
}

TEST_F(Bounds, convert_with_a_directory_as_standard_input_fails) {
  const Result r = run_rotrax("convert --from quat --to rotvec", dir_, dir_);
  EXPECT_NE(r.status, 0) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("standard input is a directory"));
  EXPECT_TRUE(r.out.empty());
}

TEST_F(Bounds, convert_refuses_a_row_whose_conversion_is_not_finite) {
  // The rotation vector's norm overflows to inf: its quaternion would be nan. No row is written.
  const std::string in = write("in.txt", "0 0 0.5\n1e308 1e308 0\n");
  const Result r = run_rotrax("convert --from rotvec --to quat", dir_, in);
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_THAT(r.err, HasSubstr("<stdin>:2:"));
  EXPECT_TRUE(r.out.empty()) << r.out;
}

TEST(BoundsToCount, converts_only_finite_in_range_values) {
  using rotrax::bounds::to_count;
  EXPECT_EQ(to_count(0.0, 10.0), 0U);
  EXPECT_EQ(to_count(10.0, 10.0), 10U);
  EXPECT_EQ(to_count(9.99, 10.0), 9U);
  EXPECT_FALSE(to_count(10.5, 10.0));
  EXPECT_FALSE(to_count(-1.0, 10.0));
  EXPECT_FALSE(to_count(std::numeric_limits<double>::quiet_NaN(), 10.0));
  EXPECT_FALSE(to_count(std::numeric_limits<double>::infinity(), 1e18));
  EXPECT_FALSE(to_count(5e20, 1e30));  // max itself beyond uint64: never converted
}

}  // namespace
