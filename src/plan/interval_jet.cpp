// The power series of interval_jet.hpp: coefficients and their tail bounds per level.
#include "interval_jet.hpp"

namespace rotrax::ia {

Series make_series(const std::vector<double>& s_maxes, double (*next)(double c_prev, int k)) {
  constexpr int kAll = 600;
  Series s;
  double c = 1.0;
  for (int k = 0; k < kAll; ++k) {
    if (k > 0) c = next(c, k);
    s.c.push_back(c);
  }
  for (int j = 0; j <= 4; ++j) {
    for (int k = j; k < kAll; ++k) {
      double fall = 1.0;  // k! / (k-j)!, exact (below 2^53)
      for (int i = 0; i < j; ++i) fall *= static_cast<double>(k - i);
      const double m = s.c[static_cast<std::size_t>(k)] * fall;
      s.d[j].push_back(I{m, (6.0 * k + 8.0) * kU * std::abs(m) + kTiny});
    }
  }
  for (double sm : s_maxes) {
    for (std::size_t K = 2; K < 200; ++K) {
      SeriesLevel l;
      l.terms = K;
      l.s_max = sm;
      for (std::size_t k = K; k < s.c.size(); ++k) {
        const double kk = static_cast<double>(k), a = std::abs(s.c[k]);
        if (a == 0.0) break;  // underflowed (k > 85 for cos and sinc): the rest is below 1e-200
        const double p = std::pow(sm, kk - 4.0);
        l.tail[0] += a * p * sm * sm * sm * sm;
        l.tail[1] += a * kk * p * sm * sm * sm;
        l.tail[2] += a * kk * (kk - 1) * p * sm * sm;
        l.tail[3] += a * kk * (kk - 1) * (kk - 2) * p * sm;
        l.tail[4] += a * kk * (kk - 1) * (kk - 2) * (kk - 3) * p;
      }
      for (double& x : l.tail) x = 2.0 * x + 1e-300;
      if (l.tail[0] < 1e-19 && l.tail[1] < 1e-19 && l.tail[2] < 1e-19 && l.tail[3] < 1e-19) {
        s.levels.push_back(l);
        break;
      }
    }
  }
  return s;
}

const Series& cos_sqrt() {
  static const Series s = make_series({1e-3, 1e-2, 0.1, 0.5, 2.4674, 6.0, 10.0, 25.0},
                                      [](double c, int k) { return -c / ((2.0 * k - 1) * (2.0 * k)); });
  return s;
}
const Series& sinc_sqrt() {
  static const Series s = make_series({1e-3, 1e-2, 0.1, 0.5, 2.4674, 6.0, 10.0, 25.0},
                                      [](double c, int k) { return -c / ((2.0 * k) * (2.0 * k + 1)); });
  return s;
}
const Series& asin_sqrt() {
  static const Series s = make_series({1e-3, 1e-2, 0.05, 0.3, 0.45, 0.6}, [](double c, int k) {
    return c * (2.0 * k - 1) * (2.0 * k - 1) / ((2.0 * k) * (2.0 * k + 1));
  });
  return s;
}

}  // namespace rotrax::ia
