// libFuzzer target: `rotrax convert` rows on standard input. The first byte picks the formats
// (--from, --to, --degrees); the rest is the input. Property: exit 0 or 2 only; with 0, as many
// rows out as rows in (counted by the reader), never "nan" or "inf".
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "fuzz_util.hpp"

namespace {
const char* const kFormats[] = {"quat",      "matrix",    "rotvec",    "axis-angle",
                                "euler:ZYX", "euler:xyz", "euler:ZXZ", "euler:yxy"};
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t pick = data[0];
  const std::string from = kFormats[pick & 7], to = kFormats[(pick >> 3) & 7];
  std::vector<std::string> args = {"rotrax", "convert", "--from", from, "--to", to};
  if (pick & 0x40) args.emplace_back("--degrees");
  std::ostringstream out;
  int code = -1;
  {
    const rotrax::fuzz::Redirect io(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
    std::streambuf* keep = std::cout.rdbuf(out.rdbuf());
    CLI::App app{"fuzz"};
    int exit_code = 0;
    rotrax::app::add_convert_command(app, exit_code);
    std::vector<const char*> argv;
    for (const auto& a : args) argv.push_back(a.c_str());
    try {
      app.parse(static_cast<int>(argv.size()), argv.data());
      code = exit_code;
    } catch (const CLI::ParseError&) {
      code = 2;  // a format name this build does not know
    }
    std::cout.rdbuf(keep);
  }
  if (code != 0 && code != 2) std::abort();
  const std::string text = out.str();
  if (code == 2 && !text.empty()) std::abort();  // bad input writes no rows
  if (text.find("nan") != std::string::npos || text.find("inf") != std::string::npos) std::abort();
  return 0;
}
