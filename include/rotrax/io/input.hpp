// Reading inputs with a stated size cap, and quoting input text in messages. Every file rotrax
// reads (job file, --at file, waypoints_file, AMC file, convert's standard input, a plot log)
// goes through here, so a special file (/dev/zero, a directory, a socket) can neither grow a
// reader without bound nor pass as an empty file, and no message echoes raw control bytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>

namespace rotrax::io {

// Size caps [bytes] (README "Input size caps" states them; tests/app/io_limits_test.cpp checks it).
inline constexpr std::size_t kMiB = std::size_t{1} << 20;
inline constexpr std::size_t kJobFileCap = 64 * kMiB;    // job YAML
inline constexpr std::size_t kDataFileCap = 256 * kMiB;  // --at, waypoints_file, AMC file
inline constexpr std::size_t kStdinCap = 1024 * kMiB;    // convert's standard input
inline constexpr std::size_t kPlotLogCap = 512 * kMiB;   // rotrax plot's log
inline constexpr std::size_t kLineCap = 1 * kMiB;        // one line of a line-based input

// A refused or failed read; what() names the input ("<stdin>" or the path).
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// At most `max` characters of `text` in single quotes, with control bytes, DEL, backslash and
// quote escaped (\n, \t, \r, \0, \xHH) and "..." past the cut, for messages: e.g. 'a\x1b[2Jb'.
[[nodiscard]] std::string excerpt(std::string_view text, std::size_t max = 60);
// The same escaping without the quotes (a quote is not escaped): for a whole message.
[[nodiscard]] std::string escape(std::string_view text, std::size_t max);

// A path for a message: escaped as above (no quotes added when clean), at most 200 characters.
[[nodiscard]] std::string show_path(const std::filesystem::path& p);

// An input stream over a file descriptor: a regular file, a FIFO or (for standard input) any
// readable stream; at most `cap` bytes. Past the cap, or on a read error, reading stops and
// check() throws InputError naming the input. A directory, a device or a socket as a named
// file is refused when opening (InputError "PATH: is a directory", ...).
class Input {
 public:
  // A named file. `what` describes it in messages ("the job file", "the --at file").
  Input(const std::filesystem::path& path, std::size_t cap, std::string_view what);
  // Standard input (fd 0): any readable stream; a directory or a closed descriptor is refused.
  static Input standard_input(std::size_t cap);
  Input(Input&&) noexcept;
  Input& operator=(Input&&) noexcept;
  ~Input();

  // Reads one line (without '\n') into `line`; false at the end or on an error (then check()).
  // A line longer than kLineCap is an error.
  bool getline(std::string& line);
  // The whole rest of the input (up to the cap; check() is called).
  [[nodiscard]] std::string read_all();
  // Throws InputError when reading stopped on an error or at the cap.
  void check() const;
  [[nodiscard]] const std::string& name() const noexcept;

 private:
  struct State;
  explicit Input(std::unique_ptr<State> s);
  std::unique_ptr<State> s_;
};

// The whole file (regular or FIFO), at most `cap` bytes; throws InputError.
[[nodiscard]] std::string read_file(const std::filesystem::path& path, std::size_t cap, std::string_view what);

}  // namespace rotrax::io
