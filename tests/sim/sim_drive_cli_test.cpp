// rotrax-sim-drive's command line (issues 15 item 9, 16 item 8): every bad argument is exit 2 with
// an error naming the option, like rotrax itself (CLI11's own codes were 105 and 109, and
// `--fault emcy@soon` ended in an uncaught exception). Parsing happens before any CAN interface
// is opened, so no vcan is needed.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

struct CliRun {
  int status = -1;
  std::string err;
};

CliRun sim_drive(const std::string& args) {
  const auto err = std::filesystem::temp_directory_path() / ("sim_drive_cli_" + std::to_string(::getpid()) + ".err");
  const std::string cmd =
      std::string("'") + ROTRAX_SIM_DRIVE + "' " + args + " > /dev/null 2> '" + err.string() + "' < /dev/null";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  std::filesystem::remove(err);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, s.str()};
}

struct Case {
  const char* args;
  const char* names;  // what the message must name
};

TEST(SimDriveCli, every_bad_argument_exits_2_with_a_named_error) {
  const Case cases[] = {
      {"--node 0", "--node"},
      {"--node 200", "--node"},
      {"--nonsense", "--nonsense"},
      {"--fault emcy@soon", "--fault 'emcy@soon'"},
      {"--fault emcy@1x", "--fault 'emcy@1x'"},
      {"--fault emcy@-1", "--fault 'emcy@-1'"},
      {"--fault emcy", "--fault 'emcy'"},
      {"--fault meltdown@1", "--fault 'meltdown@1'"},
      {"--quick-stop-option 9", "--quick-stop-option"},
      {"--quick-stop-decel 0", "--quick-stop-decel"},
      {"--counts-per-rev -5", "--counts-per-rev"},
      {"--heartbeat-ms 70000", "--heartbeat-ms"},
      {"--abort-index 70000", "--abort-index"},
      {"--duration nan", "--duration"},
      {"--position inf", "--position"},
  };
  for (const Case& c : cases) {
    const CliRun r = sim_drive(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("rotrax-sim-drive: error:"), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.names), std::string::npos) << c.args << ": " << r.err;
  }
}

TEST(SimDriveCli, help_is_not_an_error) {
  const CliRun r = sim_drive("--help");
  EXPECT_EQ(r.status, 0) << r.err;
}

}  // namespace
