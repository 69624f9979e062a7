// Test support: runs the built rotrax CLI through the shell and collects its exit status and
// output (stdout and stderr go through files in a folder the test owns).
#pragma once

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rotrax::testing {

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

}  // namespace rotrax::testing
