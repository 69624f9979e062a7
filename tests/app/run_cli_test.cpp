// CLI tests of `rotrax run` and `rotrax plot`: the built binary on small job files written here,
// on the simulated backend. Outcomes and figures are checked on simulated time (--sim-time), so a
// stall of this shared machine cannot change them; one run on the real clock only checks that a
// report is produced, and the signal tests need the real clock (a plan long enough to be
// interrupted). Checked: exit status (0 completed, 1 fault, 2 bad config), the JSON report and the
// CSV log columns.
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <numbers>
#include <thread>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include "../support/cli.hpp"

namespace {

using rotrax::test::Result;
using rotrax::test::run_rotrax;
using rotrax::test::slurp;

namespace fs = std::filesystem;

class RunCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("rotrax_run_" + std::to_string(::getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }
  Result rotrax(const std::string& args) const { return run_rotrax(args, dir_); }
  [[nodiscard]] std::string path(const std::string& name) const {
    std::ostringstream q;
    q << '\'' << (dir_ / name).string() << '\'';
    return q.str();
  }
  [[nodiscard]] nlohmann::json report() const { return nlohmann::json::parse(slurp(dir_ / "report.json")); }

  // Starts `rotrax run CONFIG --report report.json` with stdout to out.txt; returns once it has
  // printed its "started" line (the loop is about to run), or -1 after 20 s.
  pid_t start_run(const fs::path& config) const {
    const pid_t pid = fork();
    if (pid == 0) {
      const int fd = ::open((dir_ / "out.txt").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(fd, STDOUT_FILENO);
      const std::string bin = std::string(ROTRAX_BINARY_DIR) + "/rotrax";
      const std::string rep = (dir_ / "report.json").string();
      execl(bin.c_str(), bin.c_str(), "run", config.c_str(), "--report", rep.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    for (int i = 0; i < 2000; ++i) {
      if (slurp(dir_ / "out.txt").find("started") != std::string::npos) return pid;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    return -1;
  }
  static int wait_exit(pid_t pid) {
    int raw = 0;
    waitpid(pid, &raw, 0);
    return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  }

  fs::path dir_;
};

// A pan-tilt job of 0.4 s: only the tilt moves. Path tolerance off unless a test sets it, so a
// stall of this shared machine cannot end a real-clock run that is meant to complete.
std::string job(const std::string& controller, const std::string& backend_extra) {
  return R"(trajectory:
  rate_hz: 500
  waypoints:
    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}
    - {t: 0.4, euler: {seq: ZYX, angles: [0, 10, 0], degrees: true}}
mount:
  joints:
    - {name: pan, axis: z}
    - {name: tilt, axis: y}
controller:
  goal_time: 2.0
)" + controller +
         R"(
backend:
  type: sim
)" + backend_extra +
         "\n";
}

TEST_F(RunCli, clean_run_exits_0_with_report_and_log) {
  const auto cfg = write("job.yaml", job("  path_tolerance: 0", ""));
  const Result r =
      rotrax("run " + cfg.string() + " --sim-time --report " + path("report.json") + " --log " + path("log.csv"));
  ASSERT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("completed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("wake-up latency"), std::string::npos) << r.out;

  const auto j = report();
  EXPECT_EQ(j["outcome"], "completed");
  EXPECT_EQ(j["reason"], "none");
  EXPECT_EQ(j["axes"], nlohmann::json::array({"pan", "tilt"}));
  EXPECT_EQ(j["stream"], "joints");
  EXPECT_EQ(j["rate_hz"], 500.0);
  EXPECT_EQ(j["sim_time"], true);
  // 0.4 s at 500 Hz: 200 motion ticks, then the goal phase; on simulated time none is skipped.
  EXPECT_GE(j["stats"]["cycles"].get<int>(), 200);
  EXPECT_EQ(j["stats"]["overruns"].get<int>(), 0);
  EXPECT_EQ(j["stats"]["skipped_ticks"].get<int>(), 0);
  EXPECT_EQ(j["stats"]["log_dropped"].get<int>(), 0);
  EXPECT_TRUE(j["stats"]["wake_latency_us"].contains("p99"));
  EXPECT_TRUE(j["stats"]["tracking_error"]["tilt"].contains("rms_rad"));
  EXPECT_NEAR(j["final"]["tilt"]["command_rad"].get<double>(), 10.0 * std::numbers::pi / 180.0, 1e-9);
  EXPECT_NEAR(j["final"]["tilt"]["position_rad"].get<double>(), 10.0 * std::numbers::pi / 180.0, 0.002 + 1e-9);
  EXPECT_GT(j["backend_counters"]["writes"].get<double>(), 0.0);

  std::ifstream log(dir_ / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header,
            "cycle,time,phase,t,qw,qx,qy,qz,euler1,euler2,euler3,omega_x,omega_y,omega_z,fresh,"
            "cmd_pan,pos_pan,vel_pan,err_pan,cmd_tilt,pos_tilt,vel_tilt,err_tilt");
  std::size_t rows = 0;
  std::string line, last;
  while (std::getline(log, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, j["stats"]["cycles"].get<std::size_t>());
  EXPECT_EQ(std::count(last.begin(), last.end(), ','), std::count(header.begin(), header.end(), ','));
}

TEST_F(RunCli, a_real_clock_run_produces_a_report) {
  // Whether this run completes depends on how busy the machine is; only its report is checked.
  const auto cfg = write("job.yaml", job("  path_tolerance: 0", ""));
  const Result r = rotrax("run " + cfg.string() + " --report " + path("report.json"));
  EXPECT_TRUE(r.status == 0 || r.status == 1) << r.out << r.err;
  EXPECT_NE(r.out.find("wake-up latency"), std::string::npos) << r.out;
  const auto j = report();
  EXPECT_EQ(j["sim_time"], false);
  EXPECT_TRUE(j.contains("outcome"));
  EXPECT_GT(j["stats"]["cycles"].get<int>(), 0);
  EXPECT_TRUE(j["stats"]["wake_latency_us"].contains("p99"));
}

TEST_F(RunCli, sim_time_is_refused_for_a_backend_other_than_sim) {
  std::string text = job("", "");
  text.replace(text.find("type: sim"), 9, "type: modbus");
  const auto cfg = write("job.yaml", text);
  const Result r = rotrax("run " + cfg.string() + " --sim-time --report " + path("report.json"));
  if (r.err.find("unknown backend type") != std::string::npos) GTEST_SKIP() << "built without modbus";
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("--sim-time: only the sim backend"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'modbus'"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "report.json"));
}

TEST_F(RunCli, stuck_joint_exits_1_and_the_report_says_why) {
  const auto cfg =
      write("job.yaml", job("  path_tolerance: 0.02", "  faults:\n    - {type: joint_stuck, at_cycle: 50, axis: 1}"));
  const Result r = rotrax("run " + cfg.string() + " --sim-time --report " + path("report.json"));
  ASSERT_EQ(r.status, 1) << r.out << r.err;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "aborted");
  EXPECT_EQ(j["reason"], "path_tolerance");
  EXPECT_EQ(j["axis"], "tilt");
  EXPECT_EQ(j["stop_action"], "decelerated");
  EXPECT_GT(std::abs(j["value"].get<double>()), 0.02);
  EXPECT_NE(r.out.find("path_tolerance"), std::string::npos) << r.out;
}

TEST_F(RunCli, start_far_from_the_plan_exits_1_without_writing) {
  const auto cfg = write("job.yaml", job("", "  initial_position: [0.3, 0]"));
  const Result r = rotrax("run " + cfg.string() + " --sim-time --report " + path("report.json"));
  ASSERT_EQ(r.status, 1) << r.out << r.err;
  const auto j = report();
  EXPECT_EQ(j["outcome"], "refused");
  EXPECT_EQ(j["reason"], "start_mismatch");
  EXPECT_EQ(j["axis"], "pan");
  EXPECT_EQ(j["backend_counters"]["writes"].get<double>(), 0.0);
}

TEST_F(RunCli, unknown_backend_type_exits_2_naming_the_place_and_the_allowed_types) {
  std::string text = job("", "");
  text.replace(text.find("type: sim"), 9, "type: simm");
  const auto cfg = write("job.yaml", text);
  const Result r = rotrax("run " + cfg.string() + " --report " + path("report.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("job.yaml:14:9: backend.type"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("allowed: sim"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "report.json"));
}

TEST_F(RunCli, bad_controller_values_exit_2_with_the_key) {
  const auto cfg = write("job.yaml", job("  watchdog_cycles: 0\n", ""));
  Result r = rotrax("run " + cfg.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.watchdog_cycles"), std::string::npos) << r.err;

  write("job.yaml", job("  stop: {policy: brake}\n", ""));
  r = rotrax("run " + cfg.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("controller.stop.policy"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("hold or decelerate"), std::string::npos) << r.err;

  write("job.yaml", job("  path_tolerance: {pan: 0.1, roll: 0.1}\n", ""));
  r = rotrax("run " + cfg.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown axis 'roll'"), std::string::npos) << r.err;
}

TEST_F(RunCli, bad_sim_fault_exits_2) {
  const auto cfg = write("job.yaml", job("", "  faults:\n    - {type: joint_slowed, factor: 1.5}"));
  const Result r = rotrax("run " + cfg.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("backend.faults[0].factor"), std::string::npos) << r.err;
}

TEST_F(RunCli, bad_speed_exits_2) {
  const auto cfg = write("job.yaml", job("", ""));
  const Result r = rotrax("run " + cfg.string() + " --speed 0");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--speed"), std::string::npos) << r.err;
}

// A 20 s plan, so the signals arrive while it moves.
std::string long_job(const std::string& stop) {
  std::string text = job("  path_tolerance: 0\n" + stop, "");
  text.replace(text.find("t: 0.4"), 6, "t: 20.0");
  return text;
}

TEST_F(RunCli, sigint_stops_in_a_controlled_way_and_exits_1) {
  const auto cfg = write("job.yaml", long_job(""));
  const pid_t pid = start_run(cfg);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  const auto j = report();
  EXPECT_EQ(j["outcome"], "interrupted");
  EXPECT_EQ(j["reason"], "signal");
  EXPECT_EQ(j["stop_action"], "decelerated");
  EXPECT_LT(j["plan_time_s"].get<double>(), 20.0);
}

TEST_F(RunCli, second_sigint_during_the_stop_ends_it_at_once) {
  const auto cfg = write("job.yaml", long_job("  stop: {hold_time: 30}\n"));
  const pid_t pid = start_run(cfg);
  ASSERT_GT(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  kill(pid, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(pid, SIGINT);
  EXPECT_EQ(wait_exit(pid), 1);
  const auto j = report();
  EXPECT_EQ(j["outcome"], "interrupted");
  EXPECT_EQ(j["stop_action"], "immediate");
}

TEST_F(RunCli, plot_draws_png_and_svg_from_a_log) {
  const auto cfg = write("job.yaml", job("  path_tolerance: 0", ""));
  ASSERT_EQ(rotrax("run " + cfg.string() + " --sim-time --log " + path("log.csv")).status, 0);
  Result r = rotrax("plot " + path("log.csv") + " -o " + path("log.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string png = slurp(dir_ / "log.png");
  ASSERT_GT(png.size(), 8U);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  r = rotrax("plot " + path("log.csv") + " -o " + path("log.svg"));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(slurp(dir_ / "log.svg").find("<svg"), std::string::npos);
}

TEST_F(RunCli, plot_refuses_a_file_that_is_not_a_run_log) {
  write("other.csv", "a,b,c\n1,2,3\n");
  Result r = rotrax("plot " + path("other.csv") + " -o " + path("x.png"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("other.csv:1: column 'time' missing"), std::string::npos) << r.err;
  write("log.csv", "cycle,time,euler1,euler2,euler3,omega_x,omega_y,omega_z\n1,2,3,4,5,6,7,8\n");
  r = rotrax("plot " + path("log.csv") + " -o " + path("x.jpg"));
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(".png or .svg"), std::string::npos) << r.err;
}

}  // namespace
