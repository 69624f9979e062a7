// Shared by the libFuzzer targets: an input as a file without touching the disk (memfd), and
// std::cin / std::cout redirected around a command's run.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <streambuf>
#include <string>

namespace rotrax::fuzz {

// The bytes as a file readable at path() (/proc/self/fd/N) for the object's life.
class MemFile {
 public:
  MemFile(const std::uint8_t* data, std::size_t size) : fd_(memfd_create("rotrax-fuzz", 0)) {
    if (fd_ < 0) std::abort();
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::write(fd_, data + done, size - done);
      if (n <= 0) std::abort();
      done += static_cast<std::size_t>(n);
    }
  }
  explicit MemFile(const std::string& text)
      : MemFile(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()) {}
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  ~MemFile() { ::close(fd_); }
  [[nodiscard]] std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

// A stream buffer that drops everything (the commands' output).
class NullBuffer final : public std::streambuf {
 protected:
  int_type overflow(int_type c) override { return traits_type::not_eof(c); }
  std::streamsize xsputn(const char*, std::streamsize n) override { return n; }
};

// std::cin reads `input`, std::cout and std::cerr are dropped, until destruction.
class Redirect {
 public:
  explicit Redirect(std::string input) : in_(std::move(input)) {
    cin_ = std::cin.rdbuf(in_.rdbuf());
    cout_ = std::cout.rdbuf(&null_);
    cerr_ = std::cerr.rdbuf(&null_);
  }
  Redirect(const Redirect&) = delete;
  Redirect& operator=(const Redirect&) = delete;
  ~Redirect() {
    std::cin.rdbuf(cin_);
    std::cout.rdbuf(cout_);
    std::cerr.rdbuf(cerr_);
    std::cin.clear();
    std::cout.clear();
    std::cerr.clear();
  }

 private:
  std::istringstream in_;
  NullBuffer null_;
  std::streambuf* cin_;
  std::streambuf* cout_;
  std::streambuf* cerr_;
};

}  // namespace rotrax::fuzz
