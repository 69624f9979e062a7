// Capped input reading and escaped excerpts (see rotrax/io/input.hpp).
#include "rotrax/io/input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <vector>

namespace rotrax::io {

namespace {

std::string escaped(std::string_view text, std::size_t max, bool quote) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown == max) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      case '\0': out += "\\0"; break;
      case '\\': out += "\\\\"; break;
      case '\'': out += quote ? "\\'" : "'"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          out += "\\x";
          out += kHex[c >> 4];
          out += kHex[c & 15];
        } else {
          out += ch;
        }
    }
    ++shown;
  }
  return out;
}

}  // namespace

std::string excerpt(std::string_view text, std::size_t max) { return "'" + escaped(text, max, true) + "'"; }

std::string escape(std::string_view text, std::size_t max) { return escaped(text, max, false); }

std::string show_path(const std::filesystem::path& p) {
  const std::string& s = p.native();
  const bool clean = s.size() <= 200 && std::none_of(s.begin(), s.end(), [](char ch) {
                       const auto c = static_cast<unsigned char>(ch);
                       return c < 0x20 || c == 0x7f || c == '\\' || c == '\'';
                     });
  if (clean) return s;
  const std::string q = excerpt(s, 200);
  return q.substr(1, q.size() - 2);  // without the quotes: a path is not quoted elsewhere either
}

namespace {

constexpr std::size_t kChunk = 64 * 1024;

std::string errno_text(int e) { return std::strerror(e); }

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "is a directory";
  if (S_ISCHR(m)) return "is a character device (expected a regular file or a FIFO)";
  if (S_ISBLK(m)) return "is a block device (expected a regular file or a FIFO)";
  if (S_ISSOCK(m)) return "is a socket (expected a regular file or a FIFO)";
  return "is not a regular file or a FIFO";
}

}  // namespace

struct Input::State {
  int fd = -1;
  bool own = true;
  std::string name;
  std::size_t cap = 0;
  std::size_t total = 0;  // bytes read so far
  std::vector<char> buf;
  std::size_t pos = 0;  // next unread byte in buf
  std::size_t len = 0;  // bytes in buf
  bool eof = false;
  std::string error;  // set when reading stopped on an error

  ~State() {
    if (own && fd >= 0) ::close(fd);
  }
  // Refills buf; false at the end or on an error.
  bool fill() {
    if (eof || !error.empty()) return false;
    buf.resize(kChunk);
    pos = 0;
    len = 0;
    while (true) {
      const ssize_t n = ::read(fd, buf.data(), buf.size());
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) {
        error = name + ": read failed: " + errno_text(errno);
        return false;
      }
      if (n == 0) {
        eof = true;
        return false;
      }
      total += static_cast<std::size_t>(n);
      if (total > cap) {
        error = name + ": larger than the cap of " + std::to_string(cap / kMiB) + " MiB for " +
                "this input (see README, Input size caps)";
        return false;
      }
      len = static_cast<std::size_t>(n);
      return true;
    }
  }
};

Input::Input(std::unique_ptr<State> s) : s_(std::move(s)) {}
Input::Input(Input&&) noexcept = default;
Input& Input::operator=(Input&&) noexcept = default;
Input::~Input() = default;

Input::Input(const std::filesystem::path& path, std::size_t cap, std::string_view what)
    : s_(std::make_unique<State>()) {
  s_->name = show_path(path);
  s_->cap = cap;
  struct stat st {};
  // Checked before opening: opening a device can have effects (a serial line, a tape).
  if (::stat(path.c_str(), &st) != 0) {
    throw InputError(s_->name + ": cannot open " + std::string(what) + ": " + errno_text(errno));
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    throw InputError(s_->name + ": " + kind_of(st.st_mode) + " (" + std::string(what) + ")");
  }
  s_->fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (s_->fd < 0) throw InputError(s_->name + ": cannot open " + std::string(what) + ": " + errno_text(errno));
  if (::fstat(s_->fd, &st) != 0 || (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode))) {
    throw InputError(s_->name + ": " + kind_of(st.st_mode) + " (" + std::string(what) + ")");
  }
}

Input Input::standard_input(std::size_t cap) {
  auto s = std::make_unique<State>();
  s->fd = STDIN_FILENO;
  s->own = false;
  s->name = "<stdin>";
  s->cap = cap;
  struct stat st {};
  if (::fstat(STDIN_FILENO, &st) != 0) {
    throw InputError("<stdin>: cannot read standard input: " + errno_text(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError("<stdin>: standard input is a directory");
  const int flags = ::fcntl(STDIN_FILENO, F_GETFL);
  if (flags < 0 || (flags & O_ACCMODE) == O_WRONLY) {
    throw InputError("<stdin>: standard input is not open for reading");
  }
  return Input(std::move(s));
}

bool Input::getline(std::string& line) {
  line.clear();
  bool any = false;
  while (true) {
    if (s_->pos == s_->len && !s_->fill()) return any && s_->error.empty();
    any = true;
    const char* begin = s_->buf.data() + s_->pos;
    const char* end = s_->buf.data() + s_->len;
    const char* nl = std::find(begin, end, '\n');
    line.append(begin, nl);
    s_->pos = static_cast<std::size_t>(nl - s_->buf.data());
    if (line.size() > kLineCap) {
      s_->error = s_->name + ": a line is longer than " + std::to_string(kLineCap / kMiB) + " MiB";
      line.clear();
      return false;
    }
    if (nl != end) {
      ++s_->pos;
      return true;
    }
  }
}

std::string Input::read_all() {
  std::string out(s_->buf.data() + s_->pos, s_->buf.data() + s_->len);
  s_->pos = s_->len;
  while (s_->fill()) {
    out.append(s_->buf.data(), s_->len);
    s_->pos = s_->len;
  }
  check();
  return out;
}

void Input::check() const {
  if (!s_->error.empty()) throw InputError(s_->error);
}

const std::string& Input::name() const noexcept { return s_->name; }

std::string read_file(const std::filesystem::path& path, std::size_t cap, std::string_view what) {
  Input in(path, cap, what);
  return in.read_all();
}

}  // namespace rotrax::io
