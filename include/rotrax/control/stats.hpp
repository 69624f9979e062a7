// Loop statistics with storage sized at configure time: fixed-bin duration histograms (wake-up
// latency, compute time) and per-axis tracking error (max |e| and RMS). Recording is noexcept
// and allocation-free.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "rotrax/hal/command.hpp"

namespace rotrax {

// Durations [ns] in bins of bin_ns from 0 to bin_ns * bins; longer ones land in an overflow count.
// The exact max, min and sum are kept beside the bins. A percentile is the upper edge of the bin
// that holds it (resolution bin_ns), or the exact max when it falls in the overflow.
class DurationHistogram {
 public:
  explicit DurationHistogram(std::int64_t bin_ns = 100, std::size_t bins = 200'000);

  void record(std::int64_t ns) noexcept;
  void clear() noexcept;

  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  [[nodiscard]] std::int64_t max_ns() const noexcept { return count_ ? max_ : 0; }
  [[nodiscard]] std::int64_t min_ns() const noexcept { return count_ ? min_ : 0; }
  [[nodiscard]] double mean_ns() const noexcept;
  // p in [0, 1]; 0 with no samples.
  [[nodiscard]] std::int64_t percentile_ns(double p) const noexcept;
  [[nodiscard]] std::int64_t bin_ns() const noexcept { return bin_ns_; }

 private:
  std::int64_t bin_ns_;
  std::vector<std::uint32_t> bins_;
  std::uint64_t overflow_ = 0;
  std::uint64_t count_ = 0;
  std::int64_t max_ = 0;
  std::int64_t min_ = 0;
  double sum_ = 0.0;
};

// Tracking error e = setpoint - measured per axis [rad].
struct TrackingStats {
  std::size_t axes = 0;
  std::uint64_t samples = 0;
  std::array<double, kMaxAxes> max_abs{};      // [rad]
  std::array<double, kMaxAxes> sum_squares{};  // [rad^2]

  void record(const std::array<double, kMaxAxes>& error) noexcept;
  [[nodiscard]] double rms(std::size_t axis) const noexcept;  // [rad]
};

struct LoopStats {
  std::uint64_t cycles = 0;          // cycles run (motion, goal and stop phases)
  std::uint64_t overruns = 0;        // cycles that ended after the next deadline
  std::uint64_t skipped_ticks = 0;   // ticks jumped over by the overrun policy (never streamed)
  std::uint64_t stale_feedback = 0;  // cycles without fresh feedback
  std::uint64_t log_dropped = 0;     // log records lost because the ring was full
  DurationHistogram wake_latency;    // [ns] wake-up time - deadline
  DurationHistogram compute;         // [ns] wake-up -> write done
  TrackingStats tracking;
};

}  // namespace rotrax
