// rotrax's Modbus backend writing to a device written by others: a pymodbus server (Debian
// python3-pymodbus). The registers, decoded by pymodbus, must hold the streamed targets after
// rotrax's scaling: counts = round((sign * value + offset) * scale).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/cycle_time.hpp"
#include "peer_process.hpp"
#include "rotrax/modbus/backend.hpp"

namespace rotrax::modbus {
namespace {

using hal::Status;
using test::PeerProcess;

struct Entry {
  int cw = -1, seq = -1;
  std::vector<long long> pos, vel;
};

// One JSON line of the peer's log: {"cw": 1, "mode": 1, "seq": 5, "watchdog": 100, "pos": [..], "vel": [..]}.
Entry parse(const std::string& line) {
  Entry e;
  std::smatch m;
  if (std::regex_search(line, m, std::regex(R"("cw": (\d+))"))) e.cw = std::stoi(m[1]);
  if (std::regex_search(line, m, std::regex(R"("seq": (\d+))"))) e.seq = std::stoi(m[1]);
  auto list = [&](const char* key, std::vector<long long>& out) {
    if (!std::regex_search(line, m, std::regex(std::string("\"") + key + R"(": \[([^\]]*)\])"))) return;
    const std::string body = m[1];
    static const std::regex number(R"(-?\d+)");
    for (std::sregex_iterator it(body.begin(), body.end(), number), end; it != end; ++it) {
      out.push_back(std::stoll(it->str()));
    }
  };
  list("pos", e.pos);
  list("vel", e.vel);
  return e;
}

std::vector<Entry> read_log(const std::filesystem::path& p) {
  std::vector<Entry> v;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) v.push_back(parse(line));
  return v;
}

class PymodbusServer : public ::testing::TestWithParam<bool> {  // param: write_and_read
 protected:
  void run(WordOrder order) {
    const auto dir = std::filesystem::path(ROTRAX_BINARY_DIR) / "tests" / "modbus_peer";
    std::filesystem::create_directories(dir);
    const auto log = dir / (std::string(GetParam() ? "fc23" : "fc16") +
                            (order == WordOrder::low_first ? "_low" : "_high") + ".jsonl");
    PeerProcess peer(
        {"/usr/bin/python3", std::string(ROTRAX_SOURCE_DIR) + "/tests/modbus/peer_pymodbus_server.py", "--log",
         log.string(), "--axes", "3", "--word-order", order == WordOrder::low_first ? "low" : "high"},
        (dir / "peer_stderr.txt").string());  // pymodbus logs its shutdown there
    const std::string hello = peer.line();
    ASSERT_EQ(hello.rfind("port ", 0), 0u) << "peer said: '" << hello << "'";

    ModbusConfig c;
    c.port = static_cast<std::uint16_t>(std::stoi(hello.substr(5)));
    c.response_timeout_s = 0.5;  // a Python server on a shared machine
    c.write_and_read = GetParam();
    c.word_order = order;
    c.frozen_time_s = 0.0;  // the peer reports targets as reached at once
    c.axes = {{1e4, 1e4, 0.0, 1.0}, {2000.0, 100.0, 0.1, -1.0}, {1e4, 1e4, -0.05, 1.0}};
    ModbusBackend b(c);
    hal::BackendSetup s;
    s.axis_names = {"pan", "tilt", "roll"};
    s.period_s = 0.01;
    b.configure(s);
    b.activate();

    std::vector<Setpoint> sent;
    for (int k = 0; k < 25; ++k) {
      Setpoint sp;
      sp.joint_count = 3;
      const double t = 0.04 * k;
      sp.joint_pos = {0.7 * std::sin(t), -0.35 * t, 0.123456 * std::cos(3 * t)};
      sp.joint_vel = {0.7 * std::cos(t), -0.35, -0.370368 * std::sin(3 * t)};
      hal::Feedback fb;
      ASSERT_EQ(b.read(rotrax::test::monotonic_now(), fb), Status::ok) << b.last_error();
      ASSERT_EQ(b.write(rotrax::test::monotonic_now(), sp), Status::ok) << b.last_error();
      sent.push_back(sp);
      if (k > 0) {  // the peer reports the previous target as reached; rotrax decodes it back
        for (std::size_t i = 0; i < 3; ++i) {
          EXPECT_NEAR(fb.position[i], sent[static_cast<std::size_t>(k - 1)].joint_pos[i],
                      0.5 / c.axes[i].scale + 1e-12);
        }
      }
    }
    b.deactivate();

    const std::vector<Entry> entries = read_log(log);
    ASSERT_GE(entries.size(), sent.size() + 2);  // enable, the targets, disable
    EXPECT_EQ(entries.back().cw, kControlDisable);
    const std::size_t first = entries.size() - 1 - sent.size();
    for (std::size_t k = 0; k < sent.size(); ++k) {
      const Entry& e = entries[first + k];
      EXPECT_EQ(e.cw, kControlEnable);
      ASSERT_EQ(e.pos.size(), 3u);
      for (std::size_t i = 0; i < 3; ++i) {
        const AxisScaling& a = c.axes[i];
        EXPECT_EQ(e.pos[i], std::llround((a.sign * sent[k].joint_pos[i] + a.offset) * a.scale))
            << "write " << k << " axis " << i;
        EXPECT_EQ(e.vel[i], std::llround(a.sign * sent[k].joint_vel[i] * a.velocity_scale))
            << "write " << k << " axis " << i;
      }
      if (k > 0) {
        EXPECT_EQ(e.seq, (entries[first + k - 1].seq + 1) % 65536);
      }
    }
  }
};

TEST_P(PymodbusServer, registers_hold_the_scaled_targets_high_word_first) { run(WordOrder::high_first); }
TEST_P(PymodbusServer, registers_hold_the_scaled_targets_low_word_first) { run(WordOrder::low_first); }

// A whole `rotrax run` (plan, sampler, loop, backend) into the pymodbus device: every target the
// device received is one of the run's commands (its CSV log) scaled to counts, and the last one
// is the plan's end.
TEST(PymodbusServerRun, a_rotrax_run_leaves_the_planned_targets_in_the_registers) {
  const auto dir = std::filesystem::path(ROTRAX_BINARY_DIR) / "tests" / "modbus_peer";
  std::filesystem::create_directories(dir);
  const auto log = dir / "run.jsonl";
  PeerProcess peer({"/usr/bin/python3", std::string(ROTRAX_SOURCE_DIR) + "/tests/modbus/peer_pymodbus_server.py",
                    "--log", log.string()},
                   (dir / "run_peer_stderr.txt").string());
  const std::string hello = peer.line();
  ASSERT_EQ(hello.rfind("port ", 0), 0u) << "peer said: '" << hello << "'";
  std::ofstream(dir / "run.yaml")
      << "trajectory:\n  rate_hz: 50\n  euler: ZYX\n  waypoints:\n"
      << "    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}\n"
      << "    - {t: 0.8, euler: {seq: ZYX, angles: [20, -10, 5], degrees: true}}\n"
      << "mount:\n  joints:\n    - {name: pan, axis: z}\n    - {name: tilt, axis: y}\n    - {name: roll, axis: x}\n"
      << "backend:\n  type: modbus\n  stream: joints\n  port: " << hello.substr(5)
      << "\n  response_timeout_s: 0.5\n  frozen_time_s: 0\n";
  const int rc = test::run_program({std::string(ROTRAX_BINARY_DIR) + "/rotrax", "run", (dir / "run.yaml").string(),
                                    "--log", (dir / "run.csv").string()},
                                   (dir / "run.txt").string());
  ASSERT_EQ(rc, 0) << std::ifstream(dir / "run.txt").rdbuf();

  // The commands of the run, in counts (1e-4 rad), from the CSV's cmd_<joint> columns.
  std::ifstream csv(dir / "run.csv");
  std::string line;
  std::getline(csv, line);
  std::vector<std::size_t> cols;
  std::size_t col = 0;
  for (std::size_t at = 0; at != std::string::npos; ++col) {
    const std::size_t next = line.find(',', at);
    if (line.compare(at, 4, "cmd_") == 0) cols.push_back(col);
    at = next == std::string::npos ? next : next + 1;
  }
  ASSERT_EQ(cols.size(), 3u);
  std::set<std::vector<long long>> commanded;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    std::vector<long long> counts;
    for (std::size_t c : cols) counts.push_back(std::llround(std::stod(f[c]) * 1e4));
    commanded.insert(counts);
  }
  const std::vector<Entry> entries = read_log(log);
  std::vector<const Entry*> streamed;
  for (const Entry& e : entries) {
    if (e.cw == kControlEnable) streamed.push_back(&e);
  }
  ASSERT_GT(streamed.size(), 30u);
  for (std::size_t k = 1; k < streamed.size(); ++k) {  // [0]: activation, at the measured position
    EXPECT_TRUE(commanded.count(streamed[k]->pos) == 1) << "write " << k << " is no command of the run";
  }
  const double deg = std::numbers::pi / 180.0;
  EXPECT_EQ(streamed.back()->pos, (std::vector<long long>{std::llround(20 * deg * 1e4), std::llround(-10 * deg * 1e4),
                                                          std::llround(5 * deg * 1e4)}));
}

INSTANTIATE_TEST_SUITE_P(Transactions, PymodbusServer, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& p) { return p.param ? "fc23" : "fc16_fc03"; });

}  // namespace
}  // namespace rotrax::modbus
