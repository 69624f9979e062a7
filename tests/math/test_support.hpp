// Test helpers for the math tests: a reader for the reference CSV tables in tests/data and a
// seeded source of random rotations (seed and count from ROTRAX_TEST_SEED / ROTRAX_TEST_COUNT).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace rotrax::test {

// A CSV table with a header row; cells are kept as text, numbers parsed on request.
class CsvTable {
 public:
  explicit CsvTable(const std::string& path) {
    std::ifstream in(path);
    if (!in) {
      throw std::runtime_error("cannot open " + path);
    }
    std::string line;
    std::getline(in, line);
    if (!line.empty() && line.back() == '\r') {
      line.pop_back();
    }
    const std::vector<std::string> head = split(line);
    for (std::size_t i = 0; i < head.size(); ++i) {
      index_[head[i]] = i;
    }
    while (std::getline(in, line)) {
      if (!line.empty() && line.back() == '\r') {
        line.pop_back();  // the reference files have CRLF line ends
      }
      if (!line.empty()) {
        rows_.push_back(split(line));
      }
    }
  }

  [[nodiscard]] std::size_t size() const { return rows_.size(); }
  [[nodiscard]] const std::string& text(std::size_t row, const std::string& column) const {
    return rows_.at(row).at(index_.at(column));
  }
  [[nodiscard]] double number(std::size_t row, const std::string& column) const { return std::stod(text(row, column)); }
  [[nodiscard]] Eigen::Quaterniond quat(std::size_t row, const std::string& prefix) const {
    return {number(row, prefix + "w"), number(row, prefix + "x"), number(row, prefix + "y"), number(row, prefix + "z")};
  }

 private:
  static std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) {
      out.push_back(cell);
    }
    return out;
  }

  std::map<std::string, std::size_t> index_;
  std::vector<std::vector<std::string>> rows_;
};

inline std::string data_path(const std::string& name) { return std::string(ROTRAX_TEST_DATA_DIR) + "/" + name; }

// A property test's default count: `release`, or `asan` in the AddressSanitizer build (about 10 x
// slower there; the CI's time is bounded).
constexpr std::uint64_t sanitized(std::uint64_t release, std::uint64_t asan) {
#if defined(__SANITIZE_ADDRESS__)
  (void)release;
  return asan;
#else
  (void)asan;
  return release;
#endif
}

inline std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtoull(v, nullptr, 10) : fallback;
}

// Seeded randomness for property tests. ROTRAX_TEST_SEED picks the seed (default 20261212),
// ROTRAX_TEST_COUNT the number of samples per property (default `fallback_count`).
class Random {
 public:
  Random() : seed_(env_or("ROTRAX_TEST_SEED", 20261212U)), gen_(seed_) {}

  [[nodiscard]] std::uint64_t seed() const { return seed_; }
  [[nodiscard]] static std::size_t count(std::size_t fallback_count) {
    return static_cast<std::size_t>(env_or("ROTRAX_TEST_COUNT", fallback_count));
  }

  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen_); }

  // Uniform on SO(3): a normalized 4D Gaussian (Shoemake 1992 / Marsaglia), either sign.
  Eigen::Quaterniond rotation() {
    std::normal_distribution<double> n;
    Eigen::Quaterniond q(n(gen_), n(gen_), n(gen_), n(gen_));
    return q.normalized();
  }

 private:
  std::uint64_t seed_;
  std::mt19937_64 gen_;
};

}  // namespace rotrax::test
