// CLI tests of `rotrax run --targets` (issue 14) on the sim backend and simulated time: a stream
// over standard input (a file, or a pipe kept open for the silent source) and over UDP on
// 127.0.0.1. The plan is a great circle swept at 1 rad/s (one slerp segment), so the log's commanded
// orientations are checked against that curve in closed form. The stream's limits are the job's
// `online:` section. Outcomes depend on the stream's @T times only, never on the machine's speed.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "../support/cli.hpp"

namespace {

using rotrax::test::CliDirTest;
using rotrax::test::slurp;

constexpr double kA = 2.0, kJ = 10.0;

// 3 rad about z in 3 s.
std::string job(const std::string& controller = "") {
  return R"(trajectory:
  method: slerp
  rate_hz: 1000
  waypoints:
    - {t: 0.0, quat: [1, 0, 0, 0]}
    - {t: 3.0, rotvec: [0, 0, 3.0]}
controller:
  path_tolerance: 0
  goal_time: 5
)" + controller +
         R"(
online:
  max_angular_velocity: 2.0
  max_angular_acceleration: 2.0
  max_angular_jerk: 10.0
  follow: false
backend:
  type: sim
)";
}

struct Row {
  double time, t;
  Eigen::Quaterniond q;
  Eigen::Vector3d omega;
};

// The log's rows (cycle,time,phase,t,qw,qx,qy,qz,euler1..3,omega_x..z,...).
std::vector<Row> read_log(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    Row r;
    r.time = std::stod(f[1]);
    r.t = std::stod(f[3]);
    r.q = Eigen::Quaterniond(std::stod(f[4]), std::stod(f[5]), std::stod(f[6]), std::stod(f[7]));
    r.omega = Eigen::Vector3d(std::stod(f[11]), std::stod(f[12]), std::stod(f[13]));
    rows.push_back(r);
  }
  return rows;
}

// [rad] distance of q from the great circle about z through the identity.
double deviation(const Eigen::Quaterniond& q) { return std::hypot(q.x(), q.y()) * 2.0; }

class TargetsCli : public CliDirTest {
 protected:
  std::string p(const std::string& name) const {
    std::string quoted(1, '\'');
    quoted += (dir_ / name).string();
    quoted += '\'';
    return quoted;
  }
  nlohmann::json report() const { return nlohmann::json::parse(slurp(dir_ / "report.json")); }
  std::string args(const std::string& cfg, const std::string& source) const {
    return "run " + cfg + " --sim-time --targets " + source + " --report " + p("report.json") + " --log " +
           p("log.csv");
  }
  // rotrax with standard input from a pipe: `text` is written at once and the pipe is kept open
  // until rotrax exits (a source that goes silent without ending).
  int run_with_open_pipe(const std::string& arguments, const std::string& text) {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    const pid_t pid = fork();
    if (pid == 0) {
      ::close(fds[1]);
      ::dup2(fds[0], STDIN_FILENO);
      const std::string cmd = "exec '" + std::string(ROTRAX_BINARY_DIR) + "/rotrax' " + arguments + " > " +
                              p("out.txt") + " 2> " + p("err.txt");
      execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    ::close(fds[0]);
    EXPECT_EQ(::write(fds[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
    int raw = 0;
    waitpid(pid, &raw, 0);
    ::close(fds[1]);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }
  // Runs `job` with the target lines `lines` on standard input, expects a certified stop along the
  // path no shorter than the minimal time and at most `factor` x it; prints the ratio.
  void expect_stop_within(const std::string& job, const char* lines, double factor, const char* label) {
    const std::string stream = write("targets.txt", lines);
    const auto r = rotrax::test::run_rotrax(args(job, "-"), dir_, stream);
    ASSERT_EQ(r.status, 1) << r.out << r.err;
    const auto j = report();
    EXPECT_EQ(j["stop_action"], "decelerated") << lines;
    EXPECT_EQ(j["stop_certified"], true) << lines;
    const double minimal = j["stop_minimal_s"].get<double>(), ramp = j["stop_ramp_s"].get<double>();
    EXPECT_GT(minimal, 0.0) << lines;
    EXPECT_LE(ramp, factor * minimal) << lines;
    EXPECT_GE(ramp, minimal * (1.0 - 1e-9)) << lines;
    std::printf("%s %s: %.4f x the minimal\n", label, lines, ramp / minimal);
  }
};

TEST_F(TargetsCli, speed_one_to_point_three_to_one_over_stdin_stays_on_the_path) {
  const std::string cfg = write("job.yaml", job());
  const std::string stream = write("targets.txt", "# speed changes\n@0.5,speed,0.3\nquat,1,0,0\nbogus\n@1.5,speed,1\n");
  const auto r = rotrax::test::run_rotrax(args(cfg, "-"), dir_, stream);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("targets: received 2, applied 2, rejected 2"), std::string::npos) << r.out;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["speed_changes"], 2);
  EXPECT_EQ(j["targets"]["received"], 2);
  EXPECT_EQ(j["targets"]["rejected"], 2);
  EXPECT_EQ(j["targets"]["ignored"], 1);
  EXPECT_EQ(j["targets"]["rejected_by_error"]["missing_field"], 1);
  EXPECT_EQ(j["targets"]["rejected_by_error"]["unknown_kind"], 1);
  EXPECT_EQ(j["targets"]["first_rejected"]["line"], 3);
  const auto rows = read_log(dir_ / "log.csv");
  double worst = 0.0, max_alpha = 0.0;
  int slow = 0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    worst = std::max(worst, deviation(rows[k].q));
    if (rows[k].t < 3.0) max_alpha = std::max(max_alpha, (rows[k].omega - rows[k - 1].omega).norm() * 1000.0);
    if (std::abs(rows[k].omega.norm() - 0.3) < 1e-9) ++slow;
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(max_alpha, kA * (1 + 1e-6));
  EXPECT_GT(slow, 300);
  EXPECT_NEAR(rows.back().t, 3.0, 1e-12);  // the whole path, at the end
}

// The README's demo (config/gimbal_pan_tilt.yaml: a curved bezier path stretched within its
// limits, no jerk limit) stopped at full speed at several instants, and after a slow-down to 0.3:
// certified, within 1.1 x the minimal time each (the issue's), and within 1.05 x as a regression
// bound on the README's figures (measured 1.0016-1.029 x with the phased brake; sampler_brake.cpp).
TEST_F(TargetsCli, the_demo_stops_along_its_curved_path_in_near_minimal_time) {
  const std::string demo = std::string(ROTRAX_SOURCE_DIR) + "/config/gimbal_pan_tilt.yaml";
  for (const char* lines :
       {"@0.5,stop\n", "@1.3,stop\n", "@2.5,stop\n", "@3.7,stop\n", "@4.6,stop\n", "@1,speed,0.3\n@2.5,stop\n"}) {
    expect_stop_within("'" + demo + "'", lines, 1.05, "demo stop");
  }
}

// The demo's waypoints as c2 with a jerk limit of 200 (the demo's config with `method: c2` and
// `max_angular_jerk: 200`): stops at full speed (also 0.1 s before the end at rest, where a stop
// takes 30 ms) and after a slow-down, each certified and within 1.1 x the minimal time (measured
// 1.0019-1.0843 x with SamplerSource::jerk_stop; 1.05-1.5 x on norm bounds before it).
TEST_F(TargetsCli, the_demo_as_c2_with_a_jerk_limit_stops_along_its_path_in_near_minimal_time) {
  std::string cfg = slurp(std::string(ROTRAX_SOURCE_DIR) + "/config/gimbal_pan_tilt.yaml");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const std::size_t at = cfg.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    cfg.replace(at, from.size(), to);
  };
  replace("method: bezier", "method: c2");
  replace("max_angular_acceleration: 12.0", "max_angular_acceleration: 12.0\n    max_angular_jerk: 200.0");
  const std::string job_file = write("c2_demo.yaml", cfg);
  for (const char* lines : {"@0.5,stop\n", "@2.5,stop\n", "@5.1,stop\n", "@1,speed,0.3\n@2.5,stop\n"}) {
    expect_stop_within(job_file, lines, 1.1, "c2 demo stop");
  }
}

TEST_F(TargetsCli, a_stop_line_stops_along_the_path_in_near_minimal_time) {
  const std::string cfg = write("job.yaml", job());
  const std::string stream = write("targets.txt", "@1.0,stop\n");
  const auto r = rotrax::test::run_rotrax(args(cfg, "-"), dir_, stream);
  ASSERT_EQ(r.status, 1) << r.out << r.err;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "interrupted");
  EXPECT_EQ(j["reason"], "stop_command");
  EXPECT_EQ(j["stop_action"], "decelerated");
  const double minimal = j["stop_minimal_s"].get<double>();
  EXPECT_NEAR(minimal, 1.0 / kA + kA / kJ, 1e-9);  // from 1 rad/s
  EXPECT_LE(j["stop_ramp_s"].get<double>(), 1.1 * minimal);
  EXPECT_EQ(j["stop_certified"], true);
  EXPECT_EQ(j["stop_saturated"], false);
  const auto rows = read_log(dir_ / "log.csv");
  double worst = 0.0, stop_start = -1.0, rest = -1.0;
  for (const Row& row : rows) {
    worst = std::max(worst, deviation(row.q));
    if (stop_start < 0.0 && row.time >= 1.0) stop_start = row.time;
    if (stop_start >= 0.0 && rest < 0.0 && row.omega.norm() == 0.0) rest = row.time;
  }
  EXPECT_LE(worst, 1e-9);
  ASSERT_GT(rest, 0.0);
  EXPECT_LE(rest - stop_start, 1.1 * minimal + 0.002);  // the log shows the command due, one tick late
}

TEST_F(TargetsCli, a_silent_source_brings_a_controlled_stop_after_the_timeout) {
  const std::string cfg = write("job.yaml", job("  target_timeout: 0.5"));
  const int status = run_with_open_pipe(args(cfg, "-"), "@0.2,speed,0.8\n");
  ASSERT_EQ(status, 1) << slurp(dir_ / "out.txt") << slurp(dir_ / "err.txt");
  const auto j = report();
  EXPECT_EQ(j["reason"], "target_timeout");
  EXPECT_EQ(j["stop_action"], "decelerated");
  EXPECT_NEAR(j["stop_time_s"].get<double>(), 0.7, 0.0025);
  EXPECT_EQ(j["targets"]["applied"], 1);
}

TEST_F(TargetsCli, udp_on_localhost_with_bad_datagrams) {
  const std::string cfg = write("job.yaml", job());
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string cmd = "exec '" + std::string(ROTRAX_BINARY_DIR) + "/rotrax' " + args(cfg, "udp:127.0.0.1:0") +
                            " > " + p("out.txt") + " 2> " + p("err.txt") + " < /dev/null";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // The port rotrax bound (it asked for any free one) is in its first lines.
  int port = 0;
  for (int i = 0; i < 2000 && port == 0; ++i) {
    const std::string out = slurp(dir_ / "out.txt");
    const auto at = out.find("listening on UDP port ");
    if (at != std::string::npos && out.find('\n', at) != std::string::npos) port = std::stoi(out.substr(at + 22));
    if (port == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_GT(port, 0) << slurp(dir_ / "out.txt") << slurp(dir_ / "err.txt");
  const int s = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(static_cast<std::uint16_t>(port));
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  for (const std::string d : {"@0.5,speed,0.5", "quat,1,0,0,nan", "@1.0,stop\n"}) {
    ::sendto(s, d.data(), d.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  }
  ::close(s);
  int raw = 0;
  waitpid(pid, &raw, 0);
  ASSERT_TRUE(WIFEXITED(raw));
  ASSERT_EQ(WEXITSTATUS(raw), 1) << slurp(dir_ / "out.txt") << slurp(dir_ / "err.txt");
  const auto j = report();
  EXPECT_EQ(j["reason"], "stop_command");
  EXPECT_EQ(j["speed_changes"], 1);
  EXPECT_EQ(j["targets"]["received"], 2);
  EXPECT_EQ(j["targets"]["rejected_by_error"]["not_finite"], 1);
  EXPECT_EQ(j["targets"]["sim_waits_capped"], 0);
  EXPECT_NEAR(j["stop_time_s"].get<double>(), 1.0, 0.0015);
  double worst = 0.0;
  for (const Row& row : read_log(dir_ / "log.csv")) worst = std::max(worst, deviation(row.q));
  EXPECT_LE(worst, 1e-9);
}

TEST_F(TargetsCli, orientation_targets_are_followed_and_the_run_completes_when_stdin_ends) {
  // A subject about z at 1 rad/s for 1 s, a target every 20 ms with its rate, then the end of input.
  std::string cfg_text = job();
  cfg_text.replace(cfg_text.find("  follow: false\n"), 16, "");
  const std::string cfg = write("follow.yaml", cfg_text);
  std::string lines;
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.02 * k;
    lines += "@" + std::to_string(t) + ",rotvec,0,0," + std::to_string(t) + ";omega,0,0," + (k < 50 ? "1" : "0") + "\n";
  }
  const std::string stream = write("targets.txt", lines);
  const auto r = rotrax::test::run_rotrax(args(cfg, "-"), dir_, stream);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("replans 51"), std::string::npos) << r.out;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["targets"]["received"], 51);
  EXPECT_EQ(j["targets"]["applied"], 51);
  EXPECT_EQ(j["targets"]["replans"], 51);
  EXPECT_GT(j["targets"]["peak_replan_us"].get<double>(), 0.0);
  // Ends on the last target (1 rad about z): the Euler ZYX yaw e1.
  EXPECT_NEAR(j["final"]["e1"]["command_rad"].get<double>(), 1.0, 1e-6);
  double worst = 0.0;
  for (const Row& row : read_log(dir_ / "log.csv")) worst = std::max(worst, deviation(row.q));
  EXPECT_LE(worst, 1e-9);  // every target lies on the great circle about z, so does the motion
}

TEST_F(TargetsCli, a_speed_change_while_following_is_planned_again_as_targets_arrive_and_a_stop_is_certified) {
  // The same subject; `speed,0.5` at 0.3 s while targets keep arriving every 20 ms, `stop` at 0.8 s.
  std::string cfg_text = job();
  cfg_text.replace(cfg_text.find("  follow: false\n"), 16, "");
  const std::string cfg = write("follow.yaml", cfg_text);
  std::string lines;
  for (int k = 0; k <= 50; ++k) {
    const double t = 0.02 * k;
    lines += "@" + std::to_string(t) + ",rotvec,0,0," + std::to_string(t) + ";omega,0,0,1\n";
    if (k == 15) lines += "@0.3,speed,0.5\n";
    if (k == 40) lines += "@0.8,stop\n";
  }
  const std::string stream = write("targets.txt", lines);
  const auto r = rotrax::test::run_rotrax(args(cfg, "-"), dir_, stream);
  ASSERT_EQ(r.status, 1) << r.out << r.err;
  const auto j = report();
  EXPECT_EQ(j["reason"], "stop_command");
  EXPECT_EQ(j["speed_changes"], 1);
  EXPECT_GT(j["speed_replans"].get<int>(), 0);  // the change was planned again on each new path
  EXPECT_LE(j["speed_replans_uncertified"].get<int>(), j["speed_replans"].get<int>());
  EXPECT_EQ(j["stop_certified"], true);
  double worst = 0.0;
  for (const Row& row : read_log(dir_ / "log.csv")) worst = std::max(worst, deviation(row.q));
  EXPECT_LE(worst, 1e-9);  // still on the great circle about z
}

TEST_F(TargetsCli, a_plan_line_is_spliced_and_bad_plan_files_are_refused_and_counted) {
  // Follows targets (held at rest until the first line), may load plans. Three plan lines: a missing
  // file, a file at another rate (refused, naming the key), a c2 plan of 1 rad about z (spliced).
  std::string cfg_text = job();
  cfg_text.replace(cfg_text.find("  follow: false\n"), 16, "  allow_plan: true\n");
  cfg_text.replace(cfg_text.find("    - {t: 3.0, rotvec: [0, 0, 3.0]}"), 35, "    - {t: 0.1, quat: [1, 0, 0, 0]}");
  const std::string cfg = write("splice.yaml", cfg_text);
  write("next.yaml",
        "trajectory:\n  method: c2\n  ends: rest\n  limits: {max_angular_velocity: 1.0, "
        "max_angular_acceleration: 1.5, max_angular_jerk: 8.0}\n  waypoints:\n"
        "    - {quat: [1, 0, 0, 0]}\n    - {rotvec: [0, 0, 0.4]}\n    - {rotvec: [0, 0, 1.0]}\n");
  write("rate.yaml",
        "trajectory:\n  rate_hz: 500\n  waypoints:\n    - {t: 0, quat: [1, 0, 0, 0]}\n"
        "    - {t: 1, rotvec: [0, 0, 1]}\n");
  const std::string stream =
      write("targets.txt", "@0.1,plan," + (dir_ / "missing.yaml").string() + "\n@0.15,plan," +
                               (dir_ / "rate.yaml").string() + "\n@0.2,plan," + (dir_ / "next.yaml").string() + "\n");
  const auto r = rotrax::test::run_rotrax(args(cfg, "-"), dir_, stream);
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("plans: spliced 1, refused 2"), std::string::npos) << r.out;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["targets"]["received"], 3);
  EXPECT_EQ(j["targets"]["applied"], 1);
  EXPECT_EQ(j["targets"]["refused"], 2);
  EXPECT_EQ(j["targets"]["plans_loaded"], 1);
  EXPECT_EQ(j["targets"]["plans_failed"], 2);
  EXPECT_EQ(j["targets"]["plans_spliced"], 1);
  const std::string why = j["targets"]["first_plan_error"];
  EXPECT_NE(why.find("missing.yaml"), std::string::npos) << why;
  // Ends at rest on the plan's last waypoint (1 rad about z: the ZYX yaw e1), on the path all along,
  // with |alpha| (from the commanded omega) within the plan's and the approach's limits.
  EXPECT_NEAR(j["final"]["e1"]["command_rad"].get<double>(), 1.0, 1e-9);
  const auto rows = read_log(dir_ / "log.csv");
  double worst = 0.0, max_alpha = 0.0;
  for (std::size_t k = 1; k < rows.size(); ++k) {
    worst = std::max(worst, deviation(rows[k].q));
    max_alpha = std::max(max_alpha, (rows[k].omega - rows[k - 1].omega).norm() * 1000.0);
  }
  EXPECT_LE(worst, 1e-9);
  EXPECT_LE(max_alpha, kA * (1 + 1e-6));
  EXPECT_NEAR(rows.back().omega.norm(), 0.0, 1e-9);
  // The error for a plan at another rate names the file's key (checked on its own).
  const std::string only_rate = write("rate_only.txt", "@0.1,plan," + (dir_ / "rate.yaml").string() + "\n");
  const auto r2 = rotrax::test::run_rotrax(args(cfg, "-"), dir_, only_rate);
  ASSERT_EQ(r2.status, 0) << r2.out << r2.err;
  EXPECT_NE(report()["targets"]["first_plan_error"].get<std::string>().find("trajectory.rate_hz"), std::string::npos);
}

TEST_F(TargetsCli, a_bad_source_or_config_is_refused_before_anything_runs) {
  const std::string cfg = write("job.yaml", job());
  for (const char* source : {"udp:127.0.0.1", "udp:localhost:5000", "udp:127.0.0.1:70000", "tcp:1", "file.txt"}) {
    const auto r = run("run " + cfg + " --sim-time --targets " + source);
    EXPECT_EQ(r.status, 2) << source << r.out << r.err;
    EXPECT_NE(r.err.find("--targets"), std::string::npos) << r.err;
  }
  const std::string bad = write("bad.yaml", job("  target_timeout: -1"));
  const auto r = run("run " + bad + " --sim-time --targets -");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.target_timeout"), std::string::npos) << r.err;
  std::string no_jerk = job();
  no_jerk.replace(no_jerk.find("  max_angular_jerk: 10.0\n"), 25, "");
  const auto r2 = run("run " + write("nojerk.yaml", no_jerk) + " --sim-time");
  EXPECT_EQ(r2.status, 2);
  EXPECT_NE(r2.err.find("online.max_angular_jerk"), std::string::npos) << r2.err;
}

TEST_F(TargetsCli, the_target_simulator_refuses_bad_arguments_with_exit_2) {
  const std::string bin = "'" + std::string(ROTRAX_BINARY_DIR) + "/rotrax-sim-target'";
  for (const char* bad : {"", "--udp nonsense", "--udp 127.0.0.1:0", "--udp 127.0.0.1:70000", "--udp ::1:5000",
                          "--udp 127.0.0.1:5005 --rate 0", "--udp 127.0.0.1:5005 --period -1",
                          "--udp 127.0.0.1:5005 --amplitude nan", "--udp 127.0.0.1:5005 --bogus"}) {
    const int raw = std::system((bin + " " + bad + " > /dev/null 2>&1").c_str());
    EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 2) << bad;
  }
  // A short valid run sends its datagrams (nobody listens: UDP does not care) and exits 0.
  const int raw = std::system((bin + " --udp 127.0.0.1:9 --rate 100 --duration 0.05 --stop > /dev/null 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0);
}

}  // namespace
