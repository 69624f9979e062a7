// Outputs written through a temporary file and renamed into place (see output_file.hpp).
#include "output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <utility>

#include "rotrax/io/input.hpp"

namespace rotrax::app {
namespace {

constexpr std::size_t kBuffer = 64 * 1024;

struct Identity {
  dev_t dev = 0;
  ino_t ino = 0;
  bool exists = false;  // the file itself exists (dev/ino are its own)
  bool device = false;  // a character device (/dev/null, a terminal): shared by design
  std::string leaf;     // when !exists: dev/ino are the folder's and this is the name
};

std::filesystem::path folder_of(const std::filesystem::path& p) {
  return p.has_parent_path() ? p.parent_path() : std::filesystem::path(".");
}

std::optional<Identity> identity(const std::filesystem::path& p) {
  struct stat st {};
  Identity id;
  if (::stat(p.c_str(), &st) == 0) {
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.exists = true;
    id.device = S_ISCHR(st.st_mode);
    return id;
  }
  if (::stat(folder_of(p).c_str(), &st) == 0) {
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.leaf = p.filename().string();
    return id;
  }
  return std::nullopt;  // no folder: OutputFile reports it
}

bool same(const Identity& a, const Identity& b) {
  return a.exists == b.exists && a.dev == b.dev && a.ino == b.ino && a.leaf == b.leaf;
}

}  // namespace

void check_distinct(const std::vector<NamedFile>& inputs, const std::vector<NamedFile>& outputs) {
  std::vector<std::pair<const NamedFile*, Identity>> seen;
  for (const NamedFile& in : inputs) {
    if (in.path.empty()) continue;
    if (auto id = identity(in.path); id && id->exists) seen.emplace_back(&in, *id);
  }
  const std::size_t n_inputs = seen.size();
  for (const NamedFile& out : outputs) {
    if (out.path.empty()) continue;
    const std::optional<Identity> id = identity(out.path);
    if (!id) continue;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      if (!same(seen[i].second, *id)) continue;
      if (i < n_inputs) {
        throw OutputPathError(out.role + ": " + io::show_path(out.path) + " is " + seen[i].first->role + " (" +
                              io::show_path(seen[i].first->path) + "); an output must not overwrite an input");
      }
      if (!id->device) {
        throw OutputPathError(out.role + ": " + io::show_path(out.path) + " is the same file as " +
                              seen[i].first->role + " (" + io::show_path(seen[i].first->path) +
                              "); two outputs must be two files");
      }
    }
    seen.emplace_back(&out, *id);
  }
}

OutputFile::OutputFile(std::filesystem::path path, std::string role) : path_(std::move(path)), role_(std::move(role)) {
  const std::string shown = io::show_path(path_);
  struct stat st {};
  if (path_.empty()) throw OutputPathError(role_ + ": expected a file name, got an empty one");
  if (::stat(path_.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) throw OutputPathError(role_ + ": " + shown + " is a directory (expected a file name)");
    if (!S_ISREG(st.st_mode)) {
      // A FIFO, /dev/null, a terminal: written directly (renaming onto it would replace it).
      fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
      if (fd_ < 0) throw OutputPathError(role_ + ": cannot open " + shown + ": " + std::strerror(errno));
      return;
    }
  }
  const std::filesystem::path folder = folder_of(path_);
  struct stat fst {};
  if (::stat(folder.c_str(), &fst) != 0) {
    throw OutputPathError(role_ + ": " + shown + ": the folder " + io::show_path(folder) +
                          " does not exist: " + std::strerror(errno));
  }
  if (!S_ISDIR(fst.st_mode)) {
    throw OutputPathError(role_ + ": " + shown + ": " + io::show_path(folder) + " is not a folder");
  }
  std::string leaf = ".";
  leaf += path_.filename().string();
  leaf += ".XXXXXX";
  std::string tmpl = (folder / leaf).string();
  fd_ = ::mkostemp(tmpl.data(), O_CLOEXEC);
  if (fd_ < 0) {
    throw OutputPathError(role_ + ": cannot create a file in " + io::show_path(folder) + ": " + std::strerror(errno));
  }
  temp_ = tmpl;
  // The mode a plain open() would give: the existing file's, or 0666 less the umask.
  mode_t mode = 0;
  if (::stat(path_.c_str(), &st) == 0) {
    mode = st.st_mode & 07777;
  } else {
    const mode_t mask = ::umask(0);
    ::umask(mask);
    mode = 0666 & ~mask;
  }
  (void)::fchmod(fd_, mode);
}

OutputFile OutputFile::standard_output() {
  OutputFile f;
  f.path_ = "<stdout>";
  f.role_ = "standard output";
  f.fd_ = STDOUT_FILENO;
  f.own_fd_ = false;
  struct stat st {};
  if (::fstat(STDOUT_FILENO, &st) != 0) {
    throw OutputPathError("standard output is closed: " + std::string(std::strerror(errno)));
  }
  const int flags = ::fcntl(STDOUT_FILENO, F_GETFL);
  if (flags < 0 || (flags & O_ACCMODE) == O_RDONLY) throw OutputPathError("standard output is not open for writing");
  return f;
}

OutputFile::OutputFile(OutputFile&& o) noexcept
    : path_(std::move(o.path_)),
      temp_(std::move(o.temp_)),
      role_(std::move(o.role_)),
      fd_(std::exchange(o.fd_, -1)),
      own_fd_(o.own_fd_),
      committed_(std::exchange(o.committed_, true)),
      buf_(std::move(o.buf_)) {}

OutputFile& OutputFile::operator=(OutputFile&& o) noexcept {
  if (this != &o) {
    discard();
    path_ = std::move(o.path_);
    temp_ = std::move(o.temp_);
    role_ = std::move(o.role_);
    fd_ = std::exchange(o.fd_, -1);
    own_fd_ = o.own_fd_;
    committed_ = std::exchange(o.committed_, true);
    buf_ = std::move(o.buf_);
  }
  return *this;
}

OutputFile::~OutputFile() { discard(); }

void OutputFile::discard() noexcept {
  if (own_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
  committed_ = true;
}

std::string OutputFile::describe() const {
  if (!own_fd_) return role_;
  return role_ + " " + io::show_path(path_);
}

void OutputFile::fail(const std::string& what, int err) {
  throw OutputWriteError(describe() + ": " + what + ": " + std::strerror(err));
}

void OutputFile::write(std::string_view text) {
  buf_.append(text);
  if (buf_.size() >= kBuffer) flush();
}

void OutputFile::flush() {
  if (fd_ < 0) {  // handed over: nothing of ours to write
    buf_.clear();
    return;
  }
  std::size_t done = 0;
  while (done < buf_.size()) {
    const ssize_t n = ::write(fd_, buf_.data() + done, buf_.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      buf_.clear();
      fail("write failed", errno);
    }
    done += static_cast<std::size_t>(n);
  }
  buf_.clear();
}

std::filesystem::path OutputFile::hand_over() {
  flush();
  if (own_fd_ && fd_ >= 0) ::close(fd_);
  fd_ = -1;
  return temp_.empty() ? path_ : temp_;
}

void OutputFile::commit() {
  flush();
  if (fd_ >= 0 && own_fd_) {
    if (!temp_.empty() && ::fsync(fd_) != 0 && errno != EINVAL) fail("flushing to disk failed", errno);
    const int fd = std::exchange(fd_, -1);
    if (::close(fd) != 0) fail("close failed", errno);
  }
  if (!temp_.empty()) {
    if (::rename(temp_.c_str(), path_.c_str()) != 0) fail("renaming the finished file into place failed", errno);
  }
  committed_ = true;
}

}  // namespace rotrax::app
