// Golden-section search of a stop's duration over its braking rate (time_scale.cpp, stop_jerk.cpp).
// Private to src/control.
#pragma once

namespace rotrax::control_detail {

// The two last probes of a golden-section search for the minimum of f on [lo, hi], 24 steps
// (bounded work, no allocation): the caller takes the better of them against its own best.
struct GoldenProbes {
  double x1, t1, x2, t2;
};
template <class F>
GoldenProbes golden_section(double lo, double hi, F&& f) noexcept {
  constexpr double kGolden = 0.6180339887498949;
  double x1 = hi - kGolden * (hi - lo), x2 = lo + kGolden * (hi - lo);
  double t1 = f(x1), t2 = f(x2);
  for (int it = 0; it < 24; ++it) {
    if (t1 <= t2) {
      hi = x2, x2 = x1, t2 = t1, x1 = hi - kGolden * (hi - lo), t1 = f(x1);
    } else {
      lo = x1, x1 = x2, t1 = t2, x2 = lo + kGolden * (hi - lo), t2 = f(x2);
    }
  }
  return {x1, t1, x2, t2};
}

}  // namespace rotrax::control_detail
