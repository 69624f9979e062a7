#include "rotrax/control/stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rotrax {

DurationHistogram::DurationHistogram(std::int64_t bin_ns, std::size_t bins) : bin_ns_(bin_ns), bins_(bins, 0) {
  if (bin_ns <= 0 || bins == 0) throw std::invalid_argument("DurationHistogram: bin_ns and bins must be > 0");
}

void DurationHistogram::record(std::int64_t ns) noexcept {
  ns = std::max<std::int64_t>(ns, 0);
  const auto bin = static_cast<std::uint64_t>(ns / bin_ns_);
  if (bin < bins_.size()) {
    ++bins_[bin];
  } else {
    ++overflow_;
  }
  if (count_ == 0) {
    max_ = min_ = ns;
  } else {
    max_ = std::max(max_, ns);
    min_ = std::min(min_, ns);
  }
  ++count_;
  sum_ += static_cast<double>(ns);
}

void DurationHistogram::clear() noexcept {
  std::fill(bins_.begin(), bins_.end(), 0U);
  overflow_ = count_ = 0;
  max_ = min_ = 0;
  sum_ = 0.0;
}

double DurationHistogram::mean_ns() const noexcept { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }

std::int64_t DurationHistogram::percentile_ns(double p) const noexcept {
  if (count_ == 0) return 0;
  p = std::clamp(p, 0.0, 1.0);
  // The rank of the sample at or below which a fraction p lies (1-based, nearest-rank method).
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < bins_.size(); ++i) {
    seen += bins_[i];
    if (seen >= rank) return std::min(static_cast<std::int64_t>(i + 1) * bin_ns_, max_);
  }
  return max_;
}

void TrackingStats::record(const std::array<double, kMaxAxes>& error) noexcept {
  for (std::size_t i = 0; i < axes; ++i) {
    const double e = std::abs(error[i]);
    max_abs[i] = std::max(max_abs[i], e);
    sum_squares[i] += e * e;
  }
  ++samples;
}

double TrackingStats::rms(std::size_t axis) const noexcept {
  return samples && axis < axes ? std::sqrt(sum_squares[axis] / static_cast<double>(samples)) : 0.0;
}

}  // namespace rotrax
