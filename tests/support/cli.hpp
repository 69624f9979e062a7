// Test support: runs the built rotrax CLI through the shell and collects its exit status and
// output (stdout and stderr go through files in a folder the test owns).
#pragma once

#include <sys/wait.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace rotrax::test {

struct Result {
  int status = -1;  // exit status, or -1 when rotrax did not exit normally
  std::string out;
  std::string err;
};

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `rotrax ARGS < STDIN` (stdin: a file; empty: /dev/null), output kept in dir/out.txt, dir/err.txt.
inline Result run_rotrax(const std::string& args, const std::filesystem::path& dir,
                         const std::filesystem::path& stdin_file = {}) {
  std::ostringstream cmd;
  cmd << '\'' << ROTRAX_BINARY_DIR << "/rotrax' " << args << " > '" << (dir / "out.txt").string() << "' 2> '"
      << (dir / "err.txt").string() << "' < '" << (stdin_file.empty() ? "/dev/null" : stdin_file.string()) << '\'';
  const int raw = std::system(cmd.str().c_str());
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(dir / "out.txt"), slurp(dir / "err.txt")};
}

// A test with its own temporary folder (named after the suite, the process and the test) in
// which it writes job files and runs the CLI.
class CliDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string("rotrax_") + info->test_suite_name() + "_" + std::to_string(::getpid()) + "_" + info->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name) << text;
    return (dir_ / name).string();
  }
  Result run(const std::string& args) { return run_rotrax(args, dir_); }
  std::filesystem::path dir_;
};

}  // namespace rotrax::test
