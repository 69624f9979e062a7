// rotrax-sim-modbus as a program: every bad argument exits 2 naming its option before anything
// starts, and `--rtu --link PATH` replaces only a link the program made (a symlink to /dev/pts/N),
// never a user's file.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../modbus/peer_process.hpp"

namespace {

using rotrax::modbus::test::PeerProcess;
using rotrax::modbus::test::run_program;
namespace fs = std::filesystem;

const std::string kSim = std::string(ROTRAX_BINARY_DIR) + "/rotrax-sim-modbus";

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(ROTRAX_BINARY_DIR) / "tests" / "sim_cli" / (name + "." + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct BadArgs {
  std::vector<std::string> args;
  std::string names;  // what the message must mention
};

class SimBadArguments : public ::testing::TestWithParam<BadArgs> {};

TEST_P(SimBadArguments, exit_2_with_the_option_named) {
  const fs::path d = scratch("bad");
  std::vector<std::string> argv{kSim};
  argv.insert(argv.end(), GetParam().args.begin(), GetParam().args.end());
  const fs::path out = d / "out.txt";
  EXPECT_EQ(run_program(argv, out.string()), 2);
  const std::string text = slurp(out);
  EXPECT_NE(text.find(GetParam().names), std::string::npos) << text;
  EXPECT_EQ(text.find("serving"), std::string::npos) << text;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SimBadArguments,
    ::testing::Values(BadArgs{{"--fault", "no-reply", "--fault-after", "-1"}, "--fault-after"},
                      BadArgs{{"--fault-after", "ten"}, "--fault-after"},
                      BadArgs{{"--fault-after", "99999999999999999999999"}, "--fault-after"},
                      BadArgs{{"--unit-id", "0"}, "--unit-id"}, BadArgs{{"--unit-id", "248"}, "--unit-id"},
                      BadArgs{{"--unit-id", "-3"}, "--unit-id"}, BadArgs{{"--axes", "7"}, "--axes"},
                      BadArgs{{"--axes", "0"}, "--axes"}, BadArgs{{"--rtu", "--baud", "0"}, "--baud"},
                      BadArgs{{"--baud", "9600"}, "--baud"},  // tcp
                      BadArgs{{"--noise", "-1"}, "--noise"}, BadArgs{{"--noise", "nan"}, "--noise"},
                      BadArgs{{"--limit", "1:0"}, "--limit"}, BadArgs{{"--limit", "nan:1"}, "--limit"},
                      BadArgs{{"--limit", "-inf:1"}, "--limit"}, BadArgs{{"--limit", "1"}, "--limit"},
                      BadArgs{{"--fault", "exception:0"}, "--fault"}, BadArgs{{"--fault", "exception:256"}, "--fault"},
                      BadArgs{{"--fault", "frozen-echo:3"}, "--fault"}, BadArgs{{"--fault", "melt"}, "--fault"},
                      BadArgs{{"--fault", "bad-crc"}, "--fault"},
                      BadArgs{{"--rtu", "--fault", "disconnect"}, "--fault"},
                      BadArgs{{"--tcp", "localhost:1502"}, "--tcp"}, BadArgs{{"--tcp", "0.0.0.0:1502"}, "--tcp"},
                      BadArgs{{"--tcp", "127.0.0.1:70000"}, "--tcp"}, BadArgs{{"--tcp", "127.0.0.1"}, "--tcp"},
                      BadArgs{{"--link", "/tmp/x"}, "--link"}, BadArgs{{"--rtu", "--tcp", "127.0.0.1:1"}, "--tcp"},
                      BadArgs{{"--word-order", "middle"}, "--word-order"}, BadArgs{{"--bogus"}, "--bogus"}));

TEST(SimLink, a_regular_file_is_never_replaced) {
  const fs::path d = scratch("file");
  const fs::path user = d / "notes.txt";
  std::ofstream(user) << "precious\n";
  EXPECT_EQ(run_program({kSim, "--rtu", "--link", user.string()}, (d / "out.txt").string()), 2);
  EXPECT_EQ(slurp(user), "precious\n");
  EXPECT_NE(slurp(d / "out.txt").find("refusing to replace"), std::string::npos);
}

TEST(SimLink, a_symlink_elsewhere_or_a_folder_is_never_replaced) {
  const fs::path d = scratch("other");
  const fs::path target = d / "target.txt";
  std::ofstream(target) << "x\n";
  fs::create_symlink(target, d / "link");
  EXPECT_EQ(run_program({kSim, "--rtu", "--link", (d / "link").string()}, (d / "out.txt").string()), 2);
  EXPECT_EQ(fs::read_symlink(d / "link"), target);
  fs::create_directory(d / "folder");
  EXPECT_EQ(run_program({kSim, "--rtu", "--link", (d / "folder").string()}, (d / "out2.txt").string()), 2);
  EXPECT_TRUE(fs::is_directory(d / "folder"));
}

TEST(SimLink, a_stale_link_of_ours_is_replaced_and_removed_at_exit) {
  const fs::path d = scratch("stale");
  const fs::path link = d / "gimbal";
  fs::create_symlink("/dev/pts/99999", link);  // what a killed earlier run leaves behind
  {
    PeerProcess sim({kSim, "--rtu", "--link", link.string()});
    const std::string hello = sim.line();
    ASSERT_NE(hello.find("serving rtu on /dev/pts/"), std::string::npos) << hello;
    const std::string pty =
        hello.substr(hello.find("/dev/pts/"), hello.find(' ', hello.find("/dev/pts/")) - hello.find("/dev/pts/"));
    EXPECT_EQ(fs::read_symlink(link).string(), pty);
  }
  EXPECT_FALSE(fs::exists(fs::symlink_status(link)));
}

}  // namespace
