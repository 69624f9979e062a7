// Full `rotrax run`s over Modbus: the rotrax CLI against rotrax-sim-modbus (its own process) over
// TCP loopback and RTU on a pseudo-terminal, for the normal path and each injected fault; the
// registers left in the gimbal are read back at the end.
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <modbus/modbus.h>

#include "peer_process.hpp"

namespace {

using rotrax::modbus::test::PeerProcess;
using rotrax::modbus::test::run_program;
using ::testing::HasSubstr;

const std::string kBin = ROTRAX_BINARY_DIR;

// The run loop and the gimbal both run on the real clock; what a test checks must not depend on
// how busy this shared machine is. A run that must complete gets no path tolerance (a stall lets
// the gimbal run off the plan), 30 s to settle and 5 s response timeouts. A run that must end in
// an injected fault gets a 20 s plan: the fault, due after 100 requests (0.5 to 1 s of cycles),
// arrives long before the end however many ticks a stall skips; only the timeout faults keep a
// short response timeout (the gimbal's reply is at least 400 ms late, or never comes).
enum class Expect { completion, fault, timeout_fault };

// Final waypoint ZYX (20, -10, 5) degrees: with the z, y, x mount the joints end at those angles.
std::string job(const std::string& link, int rate_hz, bool fc23, Expect expect = Expect::completion) {
  const bool complete = expect == Expect::completion;
  std::ostringstream s;
  s << "trajectory:\n  rate_hz: " << rate_hz << "\n  euler: ZYX\n  waypoints:\n"
    << "    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}\n"
    << "    - {t: " << (complete ? "1.5" : "20.0") << ", euler: {seq: ZYX, angles: [20, -10, 5], degrees: true}}\n"
    << "mount:\n  joints:\n    - {name: pan, axis: z}\n    - {name: tilt, axis: y}\n    - {name: roll, axis: x}\n"
    << "controller:\n  path_tolerance: " << (complete ? "0" : "0.3")
    << "\n  goal_tolerance: 0.002\n  goal_time: " << (complete ? "30.0" : "2.0") << "\n"
    << "backend:\n  type: modbus\n  stream: joints\n"
    << link << "  write_and_read: " << (fc23 ? "true" : "false")
    << "\n  response_timeout_s: " << (expect == Expect::timeout_fault ? "0.2" : "5.0") << "\n  stall_cycles: 5\n"
    << "  watchdog_ms: 2000\n";  // the machine is shared: a stalled test process must not trip the gimbal
  return s.str();
}

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout + stderr
  std::string report;  // the JSON report
};

class RotraxRun : public ::testing::Test {
 protected:
  std::filesystem::path dir() const {
    const auto d = std::filesystem::path(kBin) / "tests" / "modbus_run" /
                   ::testing::UnitTest::GetInstance()->current_test_info()->name();
    std::filesystem::create_directories(d);
    return d;
  }
  static std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }
  // Starts the simulated gimbal; returns the backend lines of a job for it.
  std::string start_sim(bool rtu, const std::vector<std::string>& extra = {}) {
    std::vector<std::string> args{kBin + "/rotrax-sim-modbus"};
    if (rtu) {
      link_ = (dir() / "gimbal").string();
      args.insert(args.end(), {"--rtu", "--link", link_});
    } else {
      args.insert(args.end(), {"--tcp", "127.0.0.1:0"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    sim_ = std::make_unique<PeerProcess>(args);
    const std::string hello = sim_->line();
    EXPECT_THAT(hello, HasSubstr("serving"));
    if (rtu) return "  transport: rtu\n  device: " + link_ + "\n  baud: 115200\n";
    port_ = std::stoi(hello.substr(hello.find("127.0.0.1:") + 10));
    return "  transport: tcp\n  host: 127.0.0.1\n  port: " + std::to_string(port_) + "\n";
  }
  RunResult run(const std::string& job_text) {
    const auto d = dir();
    std::ofstream(d / "job.yaml") << job_text;
    RunResult r;
    r.exit_code =
        run_program({kBin + "/rotrax", "run", (d / "job.yaml").string(), "--report", (d / "report.json").string()},
                    (d / "output.txt").string());
    r.output = slurp(d / "output.txt");
    r.report = slurp(d / "report.json");
    return r;
  }
  // The command block the gimbal holds now, read with a plain libmodbus client (TCP only).
  std::vector<std::int32_t> held_targets() {
    modbus_t* ctx = modbus_new_tcp("127.0.0.1", port_);
    std::vector<std::int32_t> out;
    std::uint16_t r[16] = {};
    if (modbus_connect(ctx) == 0 && modbus_read_registers(ctx, 0, 16, r) == 16) {
      for (int i = 0; i < 3; ++i) out.push_back(static_cast<std::int32_t>(MODBUS_GET_INT32_FROM_INT16(r, 4 + 4 * i)));
      out.push_back(r[0]);  // controlword
    }
    modbus_close(ctx);
    modbus_free(ctx);
    return out;
  }
  std::unique_ptr<PeerProcess> sim_;
  std::string link_;
  int port_ = 0;
};

constexpr double kDeg = std::numbers::pi / 180.0;

TEST_F(RotraxRun, over_tcp_the_run_completes_and_the_gimbal_is_left_disabled_at_the_planned_end) {
  const RunResult r = run(job(start_sim(false), 100, false));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.report, HasSubstr("\"outcome\": \"completed\""));
  // stop() and deactivate() write the measured position as the target: within the goal
  // tolerance (2 mrad = 20 counts) of the plan's end.
  const std::vector<std::int32_t> held = held_targets();
  ASSERT_EQ(held.size(), 4u);
  EXPECT_NEAR(held[0], 20 * kDeg * 1e4, 20.0);
  EXPECT_NEAR(held[1], -10 * kDeg * 1e4, 20.0);
  EXPECT_NEAR(held[2], 5 * kDeg * 1e4, 20.0);
  EXPECT_EQ(held[3], 0);  // controlword: disabled at the end
}

TEST_F(RotraxRun, over_tcp_with_fc23_the_run_completes) {
  const RunResult r = run(job(start_sim(false), 100, true));
  EXPECT_EQ(r.exit_code, 0) << r.output;
}

TEST_F(RotraxRun, over_rtu_on_a_pty_the_run_completes) {
  const RunResult r = run(job(start_sim(true), 50, true));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.report, HasSubstr("\"crc_errors\": 0.0"));
}

TEST_F(RotraxRun, an_rtu_rate_beyond_the_link_is_refused_before_anything_moves) {
  const RunResult r = run(job(start_sim(true), 100, false));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("cannot carry 100 Hz"));
  EXPECT_THAT(r.output, HasSubstr("15.33 ms"));
}

struct FaultCase {
  const char* name;
  bool rtu;
  std::vector<std::string> sim_args;
  const char* expect_in_output;
  Expect expect = Expect::fault;
};

class RotraxRunFault : public RotraxRun, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(RotraxRunFault, the_run_ends_in_a_fault_naming_the_cause) {
  const FaultCase& c = GetParam();
  std::vector<std::string> args = c.sim_args;
  args.insert(args.end(), {"--fault-after", "100"});
  const RunResult r = run(job(start_sim(c.rtu, args), c.rtu ? 50 : 100, false, c.expect));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.report, HasSubstr("\"outcome\": \"aborted\""));
  EXPECT_THAT(r.output, HasSubstr(c.expect_in_output));
}

INSTANTIATE_TEST_SUITE_P(
    Faults, RotraxRunFault,
    ::testing::Values(FaultCase{"exception", false, {"--fault", "exception:4"}, "server device failure"},
                      FaultCase{"gateway", false, {"--fault", "exception:11"}, "gateway target device failed"},
                      FaultCase{"no_reply", false, {"--fault", "no-reply"}, "timeout", Expect::timeout_fault},
                      FaultCase{"slow_reply", false, {"--fault", "slow-reply:400"}, "timeout", Expect::timeout_fault},
                      FaultCase{"disconnect", false, {"--fault", "disconnect"}, "disconnected"},
                      FaultCase{"frozen_echo", false, {"--fault", "frozen-echo"}, "sequence"},
                      FaultCase{"frozen_feedback", false, {"--fault", "frozen-feedback"}, "aborted"},
                      FaultCase{"wrong_word_order", false, {"--fault", "wrong-word-order"}, "path_tolerance"},
                      FaultCase{"rtu_bad_crc", true, {"--fault", "bad-crc"}, "CRC"},
                      FaultCase{"rtu_exception", true, {"--fault", "exception:2"}, "illegal data address"}),
    [](const ::testing::TestParamInfo<FaultCase>& p) { return std::string(p.param.name); });

}  // namespace
