// Security and I/O integrity of the rotrax CLI (issue 16 items 1-4, issue 15 items 5-6): the built
// binary started with fork/exec (no shell, so file names may hold quotes and newlines), in a
// folder of the test's own, which is also the working directory of rotrax and of the gnuplot it
// starts. An injected command would `touch PWNED` there; every plot test checks it is absent.
// (About 400 lines: one fixture for every hostile-input case of the CLI's inputs and outputs.)
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../support/cli.hpp"

namespace {

namespace fs = std::filesystem;
using rotrax::test::slurp;

struct Res {
  int status = -1;
  std::string out;
  std::string err;
};

// stdin: a path to open read-only, "<closed>" for a closed descriptor, "<wronly>" for a
// write-only one. stdout: a path (default: out.txt, returned in Res::out).
struct Io {
  std::string in = "/dev/null";
  std::string out;
};

class SecioCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("rotrax_secio_" + std::to_string(::getpid()) + "_" +
                                             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name, std::ios::binary) << text;
    return dir_ / name;
  }

  Res rotrax(const std::vector<std::string>& args, const Io& io = {}) const {
    const fs::path out = io.out.empty() ? dir_ / "out.txt" : fs::path(io.out);
    const fs::path err = dir_ / "err.txt";
    const pid_t pid = fork();
    if (pid == 0) {
      if (chdir(dir_.c_str()) != 0) _exit(126);
      const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(o, 1);
      dup2(e, 2);
      if (io.in == "<closed>") {
        ::close(0);
      } else if (io.in == "<wronly>") {
        const int i = ::open("/dev/null", O_WRONLY);
        dup2(i, 0);
      } else {
        const int i = ::open(io.in.c_str(), O_RDONLY);
        dup2(i, 0);
      }
      const std::string bin = std::string(ROTRAX_BINARY_DIR) + "/rotrax";
      std::vector<char*> argv{const_cast<char*>(bin.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(bin.c_str(), argv.data());
      _exit(127);
    }
    int raw = 0;
    waitpid(pid, &raw, 0);
    return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, io.out.empty() ? slurp(out) : "", slurp(err)};
  }
  [[nodiscard]] std::string p(const std::string& name) const { return (dir_ / name).string(); }
  [[nodiscard]] bool pwned() const { return fs::exists(dir_ / "PWNED"); }
  // The names in the folder, for "no temporary file left behind".
  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> n;
    for (const auto& e : fs::directory_iterator(dir_)) n.push_back(e.path().filename().string());
    std::sort(n.begin(), n.end());
    return n;
  }
  fs::path job() const {
    return write("job.yaml", R"(trajectory:
  rate_hz: 200
  waypoints:
    - {t: 0.0, euler: {seq: ZYX, angles: [0, 0, 0], degrees: true}}
    - {t: 0.2, euler: {seq: ZYX, angles: [0, 10, 0], degrees: true}}
mount:
  joints:
    - {name: pan, axis: z}
    - {name: tilt, axis: y}
controller:
  goal_time: 2.0
  path_tolerance: 0
backend:
  type: sim
)");
  }
  // A run log of the job above, at log.csv.
  void make_log() const {
    const Res r = rotrax({"run", job().string(), "--sim-time", "--log", p("log.csv")});
    ASSERT_EQ(r.status, 0) << r.err;
  }
  void expect_picture(const std::string& name) const {
    const std::string png = slurp(dir_ / name);
    ASSERT_GT(png.size(), 8U) << name;
    EXPECT_EQ(png.substr(1, 3), "PNG");
  }

  fs::path dir_;
};

// What an attacker would put in a title, a file name or a header: each ends a gnuplot string
// or line in one quoting or another and then asks for a shell command.
const std::vector<std::string> kHostile = {
    "a'\nsystem('touch PWNED')\n#",
    "a\rsystem('touch PWNED')\r",
    "a'; system('touch PWNED'); '",
    "a\"\nsystem(\"touch PWNED\")\n\"",
    "`touch PWNED`",
    "a' . `touch PWNED` . '",
    "x = 'system(\"touch PWNED\")'\n@x\n",
    "tail backslash \\",
    "\\'\nsystem('touch PWNED')\n",
    std::string("nul\0byte\x1b[2J\a", 14) + "\nsystem('touch PWNED')",
};

TEST_F(SecioCli, plot_hostile_titles_run_no_command_and_still_draw) {
  make_log();
  for (std::size_t i = 0; i < kHostile.size(); ++i) {
    if (kHostile[i].find('\0') != std::string::npos) continue;  // an argument cannot hold NUL
    const std::string out = "t" + std::to_string(i) + ".png";
    const Res r = rotrax({"plot", p("log.csv"), "-o", p(out), "--title", kHostile[i]});
    EXPECT_EQ(r.status, 0) << i << ": " << r.err;
    expect_picture(out);
    EXPECT_FALSE(pwned()) << "title " << i << " ran a command";
  }
}

TEST_F(SecioCli, plot_hostile_log_file_names_run_no_command_and_still_draw) {
  make_log();
  const std::string log = slurp(dir_ / "log.csv");
  for (std::size_t i = 0; i < kHostile.size(); ++i) {
    std::string name = kHostile[i];
    std::replace(name.begin(), name.end(), '/', '_');
    name.erase(std::remove(name.begin(), name.end(), '\0'), name.end());
    name += ".csv";
    write(name, log);
    const std::string out = "n" + std::to_string(i) + ".png";
    const Res r = rotrax({"plot", name, "-o", out});  // the default title holds the file name
    EXPECT_EQ(r.status, 0) << i << ": " << r.err;
    expect_picture(out);
    EXPECT_FALSE(pwned()) << "file name " << i << " ran a command";
    // The output's own name may be hostile too.
    const Res r2 = rotrax({"plot", name, "-o", name + ".png"});
    EXPECT_EQ(r2.status, 0) << i << ": " << r2.err;
    expect_picture(name + ".png");
    EXPECT_FALSE(pwned()) << "output name " << i << " ran a command";
  }
}

TEST_F(SecioCli, plot_hostile_log_headers_run_no_command_and_still_draw) {
  make_log();
  std::istringstream log(slurp(dir_ / "log.csv"));
  std::string header;
  std::getline(log, header);
  const std::string rows((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  const std::vector<std::string> names = {"a');system('touch PWNED');#", "`touch PWNED`", "x\\",
                                          "a'.system(\"touch PWNED\").'", "@x"};
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::string h = header;
    for (std::size_t at; (at = h.find("tilt")) != std::string::npos;) h.replace(at, 4, names[i]);
    write("h.csv", h + "\n" + rows);
    const std::string out = "h" + std::to_string(i) + ".png";
    const Res r = rotrax({"plot", "h.csv", "-o", out});
    EXPECT_EQ(r.status, 0) << i << ": " << r.err;
    expect_picture(out);
    EXPECT_FALSE(pwned()) << "header " << i << " ran a command";
  }
}

TEST_F(SecioCli, plot_refuses_text_in_a_data_field_without_echoing_control_bytes) {
  make_log();
  std::string log = slurp(dir_ / "log.csv");
  const std::size_t row2 = log.find('\n') + 1;
  const std::size_t comma = log.find(',', row2);
  log.replace(comma + 1, log.find(',', comma + 1) - comma - 1, "1);system('touch PWNED')\x1b[2J");
  write("bad.csv", log);
  const Res r = rotrax({"plot", "bad.csv", "-o", "bad.png"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("bad.csv:2: column 'time': expected a number"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("\\x1b"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "bad.png"));
  EXPECT_FALSE(pwned());
}

// --- 16.2: outputs that would destroy inputs --------------------------------------------------

TEST_F(SecioCli, an_output_that_is_the_job_file_is_refused_by_name_symlink_and_hard_link) {
  const fs::path cfg = job();
  const std::string text = slurp(cfg);
  fs::create_symlink("job.yaml", dir_ / "sym.yaml");
  fs::create_hard_link(cfg, dir_ / "hard.yaml");
  for (const std::string& out : {p("job.yaml"), std::string("./job.yaml"), p("sym.yaml"), p("hard.yaml")}) {
    for (const char* opt : {"--log", "--report"}) {
      const Res r = rotrax({"run", cfg.string(), "--sim-time", opt, out});
      EXPECT_EQ(r.status, 2) << opt << " " << out;
      EXPECT_NE(r.err.find(std::string(opt) + ": "), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("is the job file"), std::string::npos) << r.err;
      EXPECT_EQ(r.out.find("started"), std::string::npos) << "the run started";
    }
    const Res r = rotrax({"plan", cfg.string(), "--out", out});
    EXPECT_EQ(r.status, 2) << out;
    EXPECT_NE(r.err.find("--out: "), std::string::npos) << r.err;
    EXPECT_EQ(slurp(cfg), text) << "the job file was changed through " << out;
  }
}

TEST_F(SecioCli, two_outputs_that_are_one_file_are_refused) {
  const fs::path cfg = job();
  fs::create_directories(dir_ / "sub");
  const Res r = rotrax({"run", cfg.string(), "--sim-time", "--log", p("x.out"), "--report", p("sub/../x.out")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is the same file as --report"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir_ / "x.out"));
  write("y.out", "keep");
  fs::create_hard_link(dir_ / "y.out", dir_ / "z.out");
  const Res r2 = rotrax({"run", cfg.string(), "--sim-time", "--log", p("y.out"), "--report", p("z.out")});
  EXPECT_EQ(r2.status, 2);
  EXPECT_EQ(slurp(dir_ / "y.out"), "keep");
  // /dev/null twice is fine: a device, not a file two writers would corrupt.
  EXPECT_EQ(rotrax({"run", cfg.string(), "--sim-time", "--log", "/dev/null", "--report", "/dev/null"}).status, 0);
}

TEST_F(SecioCli, outputs_over_other_inputs_are_refused) {
  write("w.csv", "t,qw,qx,qy,qz\n0,1,0,0,0\n1,0.9,0.1,0,0\n");
  write("wjob.yaml", "trajectory:\n  rate_hz: 100\n  waypoints_file: w.csv\n");
  const std::string before = slurp(dir_ / "w.csv");
  Res r = rotrax({"plan", p("wjob.yaml"), "--out", p("w.csv")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is trajectory.waypoints_file"), std::string::npos) << r.err;
  r = rotrax({"run", p("wjob.yaml"), "--sim-time", "--log", p("w.csv")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(slurp(dir_ / "w.csv"), before);
  write("at.txt", "0\n0.5\n");
  r = rotrax({"plan", p("wjob.yaml"), "--at", p("at.txt"), "--out", p("at.txt")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is the --at file"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(dir_ / "at.txt"), "0\n0.5\n");
  make_log();
  const std::string log = slurp(dir_ / "log.csv");
  r = rotrax({"plot", p("log.csv"), "-o", p("log.csv")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(slurp(dir_ / "log.csv"), log);
}

TEST_F(SecioCli, a_failed_plan_leaves_the_old_output_and_no_temporary_file) {
  const fs::path cfg = job();
  write("old.csv", "old");
  write("at.txt", "0\n99\n");  // outside the plan: refused after --out was opened
  const Res r = rotrax({"plan", cfg.string(), "--at", p("at.txt"), "--out", p("old.csv")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(slurp(dir_ / "old.csv"), "old");
  EXPECT_EQ(names(), (std::vector<std::string>{"at.txt", "err.txt", "job.yaml", "old.csv", "out.txt"}));
  // A good plan replaces it whole, with the mode a new file gets.
  ASSERT_EQ(rotrax({"plan", cfg.string(), "--out", p("new.csv")}).status, 0);
  EXPECT_EQ(slurp(dir_ / "new.csv").rfind("t,qw,qx,qy,qz", 0), 0U);
  struct stat st {};
  ASSERT_EQ(::stat(p("new.csv").c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);
}

// --- 15.5: every output is checked before anything is enabled ----------------------------------

TEST_F(SecioCli, an_output_in_a_missing_folder_is_exit_2_before_the_run_starts) {
  const fs::path cfg = job();
  for (const char* opt : {"--report", "--log"}) {
    const Res r = rotrax({"run", cfg.string(), "--sim-time", opt, p("missing/x")});
    EXPECT_EQ(r.status, 2) << opt;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
    EXPECT_EQ(r.out.find("started"), std::string::npos) << "the run started";
  }
  Res r = rotrax({"plan", cfg.string(), "--out", p("missing/x.csv")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--out: "), std::string::npos) << r.err;
  r = rotrax({"run", cfg.string(), "--sim-time", "--log", dir_.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  make_log();
  r = rotrax({"plot", p("log.csv"), "-o", p("missing/x.png")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("-o: "), std::string::npos) << r.err;
}

// --- 16.4: I/O errors ---------------------------------------------------------------------------

TEST_F(SecioCli, a_full_device_as_output_is_exit_1_naming_the_error) {
  const fs::path cfg = job();
  Res r = rotrax({"plan", cfg.string()}, {.out = "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("standard output: write failed: No space left on device"), std::string::npos) << r.err;
  r = rotrax({"plan", cfg.string(), "--out", "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--out /dev/full: write failed"), std::string::npos) << r.err;
  write("q.txt", "1,0,0,0\n");
  r = rotrax({"convert", "--from", "quat", "--to", "rotvec"}, {.in = p("q.txt"), .out = "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  r = rotrax({"run", cfg.string(), "--sim-time", "--report", "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--report /dev/full: write failed"), std::string::npos) << r.err;
  r = rotrax({"run", cfg.string(), "--sim-time", "--log", "/dev/full"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--log /dev/full: write failed"), std::string::npos) << r.err;
}

TEST_F(SecioCli, a_standard_input_that_cannot_be_read_is_exit_2) {
  for (const std::string& in : {std::string("<closed>"), std::string("<wronly>"), dir_.string()}) {
    const Res r = rotrax({"convert", "--from", "quat", "--to", "rotvec"}, {.in = in});
    EXPECT_EQ(r.status, 2) << in;
    EXPECT_NE(r.err.find("<stdin>: "), std::string::npos) << in << ": " << r.err;
  }
}

// --- 16.3 and 15.6: special files as inputs -------------------------------------------------------

TEST_F(SecioCli, special_files_as_inputs_are_refused_naming_the_path) {
  const fs::path cfg = job();
  Res r = rotrax({"plan", "/dev/zero"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/dev/zero: is a character device"), std::string::npos) << r.err;
  for (const char* cmd : {"plan", "check", "run"}) {
    r = rotrax({cmd, dir_.string()});
    EXPECT_EQ(r.status, 2) << cmd;
    EXPECT_NE(r.err.find(dir_.string() + ": is a directory"), std::string::npos) << cmd << ": " << r.err;
  }
  r = rotrax({"plan", cfg.string(), "--at", "/dev/zero"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/dev/zero: is a character device"), std::string::npos) << r.err;
  r = rotrax({"plan", cfg.string(), "--at", dir_.string()});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("is a directory"), std::string::npos) << r.err;
  for (const char* key : {"waypoints_file: /dev/zero", "waypoints_amc: {file: /dev/zero}", "waypoints_file: /tmp"}) {
    write("sp.yaml", std::string("trajectory:\n  ") + key + "\n");
    r = rotrax({"check", p("sp.yaml")});
    EXPECT_EQ(r.status, 2) << key;
    EXPECT_TRUE(r.err.find("is a character device") != std::string::npos ||
                r.err.find("is a directory") != std::string::npos)
        << key << ": " << r.err;
    EXPECT_NE(r.err.find("sp.yaml:2:"), std::string::npos) << key << ": " << r.err;
  }
  make_log();
  r = rotrax({"plot", "/dev/zero", "-o", "x.png"});
  EXPECT_EQ(r.status, 2);
}

TEST_F(SecioCli, a_fifo_is_read_as_a_stream) {
  const fs::path cfg = job();
  ASSERT_EQ(::mkfifo(p("times").c_str(), 0600), 0);
  const pid_t writer = fork();
  if (writer == 0) {
    const int fd = ::open(p("times").c_str(), O_WRONLY);
    const char text[] = "0\n0.1\n";
    (void)!::write(fd, text, sizeof text - 1);
    _exit(0);
  }
  const Res r = rotrax({"plan", cfg.string(), "--at", p("times")});
  waitpid(writer, nullptr, 0);
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 3);
}

TEST_F(SecioCli, messages_escape_control_bytes_and_quote_a_short_excerpt) {
  const std::string evil = "\x1b]0;owned\a\x1b[2J" + std::string(1, '\0') + std::string(1000000, 'x');
  write("bad.yaml", "trajectory:\n  rate_hz: \"" + evil.substr(0, 12) + "\\0" + evil.substr(13) + "\"\n");
  Res r = rotrax({"check", p("bad.yaml")});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("trajectory.rate_hz"), std::string::npos) << r.err.substr(0, 300);
  EXPECT_LT(r.err.size(), 400U) << "the whole value was echoed";
  EXPECT_TRUE(std::none_of(r.err.begin(), r.err.end(), [](char c) {
    return (static_cast<unsigned char>(c) < 0x20 && c != '\n') || c == 0x7f;
  })) << r.err;
  EXPECT_NE(r.err.find("\\x1b"), std::string::npos) << r.err;
  // A bad row of convert, and a key name from the file.
  write("q.txt", "1,0,0,\x1b[31mred\n");
  r = rotrax({"convert", "--from", "quat", "--to", "rotvec"}, {.in = p("q.txt")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  write("key.yaml", "trajectory:\n  \"rate\\e[2J\": 1\n");
  r = rotrax({"check", p("key.yaml")});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  // An argument CLI11 refuses.
  r = rotrax({"plan", "--bogus\x1b[2J"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
  // A file name in a message.
  r = rotrax({"check", "no\x1b[2Jfile.yaml"});
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err.find('\x1b'), std::string::npos) << r.err;
}

}  // namespace
