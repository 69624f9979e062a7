// rotrax::io: capped reading of a stream, refusal of special files, escaped excerpts, and the
// README's table of input size caps against the constants (a test that fails when they drift).
#include "rotrax/io/input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

namespace fs = std::filesystem;
using rotrax::io::Input;
using rotrax::io::InputError;

fs::path temp(const std::string& name) {
  const fs::path d = fs::path(::testing::TempDir()) / ("rotrax_io_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

TEST(IoExcerpt, escapes_control_bytes_quotes_and_cuts_long_text) {
  EXPECT_EQ(rotrax::io::excerpt("ab"), "'ab'");
  EXPECT_EQ(rotrax::io::excerpt(std::string("a\nb\x1b[\a\x7f", 7) + std::string(1, '\0') + "'\\"),
            "'a\\nb\\x1b[\\x07\\x7f\\0\\'\\\\'");
  EXPECT_EQ(rotrax::io::excerpt(std::string(1000, 'x')), "'" + std::string(60, 'x') + "...'");
  EXPECT_EQ(rotrax::io::show_path("/a b/c.yaml"), "/a b/c.yaml");
  EXPECT_EQ(rotrax::io::show_path("x\ny"), "x\\ny");
}

// A FIFO fed without end stops at the cap with a message naming it, instead of growing.
TEST(IoInput, a_fifo_without_end_stops_at_the_cap) {
  const fs::path f = temp("endless");
  fs::remove(f);
  ASSERT_EQ(::mkfifo(f.c_str(), 0600), 0);
  const pid_t writer = fork();
  if (writer == 0) {
    std::signal(SIGPIPE, SIG_DFL);
    const int fd = ::open(f.c_str(), O_WRONLY);
    const std::string block(4096, 'z');
    while (::write(fd, block.data(), block.size()) > 0) {
    }
    _exit(0);
  }
  {
    Input in(f, 100000, "the test input");
    std::string line;
    EXPECT_FALSE(in.getline(line));
    try {
      in.check();
      ADD_FAILURE() << "no error past the cap";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("larger than the cap"), std::string::npos) << e.what();
    }
  }
  kill(writer, SIGKILL);
  waitpid(writer, nullptr, 0);
}

TEST(IoInput, a_regular_file_past_its_cap_is_an_error_and_lines_are_read_whole) {
  const fs::path f = temp("lines.txt");
  std::ofstream(f) << "one\ntwo\n\nthree";
  Input in(f, 1000, "x");
  std::string line;
  ASSERT_TRUE(in.getline(line));
  EXPECT_EQ(line, "one");
  ASSERT_TRUE(in.getline(line));
  EXPECT_EQ(line, "two");
  ASSERT_TRUE(in.getline(line));
  EXPECT_EQ(line, "");
  ASSERT_TRUE(in.getline(line));
  EXPECT_EQ(line, "three");
  EXPECT_FALSE(in.getline(line));
  EXPECT_NO_THROW(in.check());
  EXPECT_THROW((void)rotrax::io::read_file(f, 5, "x"), InputError);
  EXPECT_EQ(rotrax::io::read_file(f, 18, "x"), "one\ntwo\n\nthree");
}

TEST(IoInput, directories_and_devices_are_refused_when_opening) {
  try {
    Input in(fs::path(::testing::TempDir()), 10, "the job file");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(": is a directory (the job file)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Input("/dev/zero", 10, "x"), InputError);
  EXPECT_THROW(Input(temp("does-not-exist"), 10, "x"), InputError);
}

// README "Input size caps": each row's MiB figure is the constant's.
TEST(IoInput, readme_states_the_caps_the_code_uses) {
  std::ifstream in(std::string(ROTRAX_SOURCE_DIR) + "/README.md");
  ASSERT_TRUE(in) << "README.md not found";
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  const auto cap_of = [&](const std::string& what) -> long {
    const std::regex row("\\| " + what + " \\| ([0-9]+) MiB \\|");
    std::smatch m;
    if (!std::regex_search(readme, m, row)) return -1;
    return std::stol(m[1]);
  };
  using namespace rotrax::io;
  EXPECT_EQ(cap_of("job file \\(YAML\\)"), static_cast<long>(kJobFileCap / kMiB));
  EXPECT_EQ(cap_of("`--at` file, `waypoints_file`, AMC file"), static_cast<long>(kDataFileCap / kMiB));
  EXPECT_EQ(cap_of("`convert` standard input"), static_cast<long>(kStdinCap / kMiB));
  EXPECT_EQ(cap_of("`plot` log"), static_cast<long>(kPlotLogCap / kMiB));
  EXPECT_EQ(cap_of("one line of a line-based input"), static_cast<long>(kLineCap / kMiB));
}

}  // namespace
