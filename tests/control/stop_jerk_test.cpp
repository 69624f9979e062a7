// The proof of jerk-limited stops along a c2 path (SamplerSource::jerk_stop_bounds, the proof
// SamplerSource::jerk_stop's plans pass, src/control/jerk_stop_proof.cpp) alone, on random
// profiles: its bounds hold at every sampled instant and stay tight, and a stop that does not end
// at rest is refused. The planned stops themselves (within the limits at every instant, on the
// path, at rest at their end) are checked in stop_time_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "../../src/control/jerk_stop_proof.hpp"
#include "../math/test_support.hpp"
#include "rotrax/control/sampler_source.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "stop_support.hpp"

namespace rotrax {
namespace {

using test::random_plan;

// The commanded |alpha| and |jerk| of the stop `prof` from plan time tau0 at loop time t (chain
// rule, time_scale.hpp); false past the plan's end.
bool commanded(const Trajectory& tr, double tau0, const ScaleProfile& prof, double t, double& alpha, double& jerk) {
  const ScaleProfile::Point pt = prof.at(t);
  const double tau = tau0 + pt.integral;
  if (tau >= tr.duration()) return false;
  const State st = tr.at(tau);
  alpha = (st.alpha * (pt.s * pt.s) + st.omega * pt.ds).norm();
  jerk = (st.jerk * (pt.s * pt.s * pt.s) + st.alpha * (3.0 * pt.s * pt.ds) + st.omega * pt.dds).norm();
  return true;
}

// A random stop from (s0, 0) to rest in the shape jerk_stop plans (s' falls in 1 to 4 pieces,
// holds in 0 to 3 with a random drift, rises in 1 to 3 and lands exactly), over about t_stop:
// false when it would not end at rest with s' <= 0 throughout.
bool random_stop(test::Random& rng, double s0, double t_stop, ProfilePieces& out) {
  out.count = 0;
  double s = s0, d = 0.0;
  const auto add = [&](double c, double h) {
    out.dds[out.count] = c;
    out.duration[out.count] = h;
    ++out.count;
    s += d * h + 0.5 * c * h * h;
    d += c * h;
  };
  const double top = s0 / t_stop * rng.uniform(1.0, 2.5);  // the |s'| the fall reaches
  const int down = 1 + static_cast<int>(rng.uniform(0.0, 3.99));
  for (int k = 0; k < down; ++k) add(-top / down / (0.3 * t_stop / down) * rng.uniform(0.7, 1.3), 0.3 * t_stop / down);
  const int hold = static_cast<int>(rng.uniform(0.0, 3.99));
  for (int k = 0; k < hold; ++k) {
    const double h = 0.2 * t_stop / std::max(hold, 1);
    add(std::max(rng.uniform(-0.5, 0.5) * top / t_stop, -0.9 * d / h), h);
  }
  const int up = 1 + static_cast<int>(rng.uniform(0.0, 2.99));
  for (int k = 0; k + 1 < up; ++k) {
    if (!(s > 0.0 && d < 0.0)) return false;
    const double c = d * d / (2.0 * s) * rng.uniform(0.5, 0.9), h = -d / (up - k) / c;
    add(c, h);
  }
  if (!(s > 0.0 && d < 0.0)) return false;
  add(d * d / (2.0 * s), -2.0 * s / d);
  return true;
}

// The proof (SamplerSource::jerk_stop_bounds) against the commanded motion, sampled at 3001
// instants and at both sides of every piece's end: random c2 plans (given and derived times),
// instants, speeds and stops of 3 ms to 0.3 s. Each bound holds at every sampled instant, and it
// is tight (its median excess over the sampled peak is small): a proof that drops a remainder (the
// path's Taylor parts per piece of plan time) or the interpolation's curvature term fails here.
TEST(JerkStop, its_proof_bounds_the_commanded_alpha_and_jerk_at_every_instant_and_is_tight) {
  test::Random rng;
  const std::size_t count = test::Random::count(test::sanitized(40, 10));
  std::size_t checked = 0;
  std::vector<double> over_a, over_j;
  for (std::size_t i = 0; i < count; ++i) {
    const Trajectory tr = random_plan(rng, static_cast<int>(3 * i + 2));  // c2
    ASSERT_EQ(tr.method(), Method::c2);
    const SamplerSource source(Sampler(tr, SamplerOptions{1000.0, EulerConvention{}, std::nullopt}));
    for (int k = 0; k < 8; ++k) {
      const double tau0 = rng.uniform(0.0, tr.duration()), s0 = rng.uniform(0.05, 1.0);
      const double t_stop = std::exp(rng.uniform(std::log(3e-3), std::log(0.3)));
      ProfilePieces pieces;
      if (!random_stop(rng, s0, t_stop, pieces)) continue;
      const ScaleProfile prof(s0, 0.0, pieces, 0.0);
      if (tau0 + prof.covered() >= tr.duration()) continue;
      double bound_a = 0.0, bound_j = 0.0;
      if (!source.jerk_stop_bounds(tau0, s0, pieces, bound_a, bound_j)) continue;
      double peak_a = 0.0, peak_j = 0.0;
      const auto look = [&](double t) {
        double a = 0.0, j = 0.0;
        if (!commanded(tr, tau0, prof, t, a, j)) return;
        peak_a = std::max(peak_a, a);
        peak_j = std::max(peak_j, j);
      };
      for (int q = 0; q <= 3000; ++q) look(prof.duration() * q / 3000.0);
      double t = 0.0;
      for (int p = 0; p < pieces.count; ++p) {
        t += pieces.duration[p];
        look(std::nextafter(t, 0.0));
        look(t);
      }
      ASSERT_LE(peak_a, bound_a * (1.0 + 1e-12)) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      ASSERT_LE(peak_j, bound_j * (1.0 + 1e-12)) << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      // The same stop with its last piece 5 % short does not come to rest (s, s' step to 0 at its
      // end): the proof refuses it.
      ProfilePieces short_end = pieces;
      short_end.duration[short_end.count - 1] *= 0.95;
      double short_a = 0.0, short_j = 0.0;
      EXPECT_FALSE(source.jerk_stop_bounds(tau0, s0, short_end, short_a, short_j))
          << "plan " << i << " tau0 " << tau0 << " s0 " << s0;
      if (peak_a > 0.0) over_a.push_back(bound_a / peak_a - 1.0);
      if (peak_j > 0.0) over_j.push_back(bound_j / peak_j - 1.0);
      ++checked;
    }
  }
  ASSERT_GT(checked, count * 2);
  std::sort(over_a.begin(), over_a.end());
  std::sort(over_j.begin(), over_j.end());
  std::printf(
      "%zu random stops: the proof's excess over the sampled peak, |alpha| median %.2e p90 %.2e, |jerk| "
      "median %.2e p90 %.2e\n",
      checked, over_a[over_a.size() / 2], over_a[over_a.size() * 9 / 10], over_j[over_j.size() / 2],
      over_j[over_j.size() * 9 / 10]);
  EXPECT_LE(over_a[over_a.size() / 2], 1e-3);
  EXPECT_LE(over_j[over_j.size() / 2], 1e-3);
}

// The proof bounds each piece of plan time over the part of an interval of loop time whose plan
// time can lie in it (control_detail::restrict): every instant of the interval whose plan time lies
// in [lo, hi] lies in the part (checked at 2001 instants of random intervals of random pieces with
// s' <= 0, plan time from the piece's own polynomial), and the part is no wider than the interval.
// An over-restricting part (a Newton step past the crossing, a chord short of it) fails here even
// where the bounds of the neighbouring pieces still happen to cover the instants it drops.
TEST(JerkStop, its_proof_restricts_an_interval_only_to_instants_whose_plan_time_lies_outside_the_piece) {
  test::Random rng;
  int restricted = 0;
  for (int i = 0; i < static_cast<int>(test::sanitized(2000, 300)); ++i) {
    const double s0 = rng.uniform(0.01, 1.0), d0 = -rng.uniform(0.0, 10.0), h = rng.uniform(1e-3, 0.3);
    // c with s' <= 0 over the piece (c <= -d0 / h) and s >= 0 at its end.
    const double c = rng.uniform(-300.0, std::max(-300.0, -d0 / h));
    const ScaleProfile::Point p0{s0, d0, c, rng.uniform(0.0, 2.0)};
    const auto at = [&](double u) {
      return ScaleProfile::Point{p0.s + p0.ds * u + 0.5 * c * u * u, p0.ds + c * u, c,
                                 p0.integral + p0.s * u + 0.5 * p0.ds * u * u + c * u * u * u / 6.0};
    };
    if (!(at(h).s >= 0.0)) continue;
    const double tau0 = rng.uniform(0.0, 10.0);
    const double ua = rng.uniform(0.0, 0.9) * h, ub = ua + rng.uniform(0.05, 1.0) * (h - ua);
    const ScaleProfile::Point pa = at(ua), pb = at(ub);
    const double ta = tau0 + pa.integral, tb = tau0 + pb.integral;
    const double lo = ta + (tb - ta) * rng.uniform(-0.2, 1.0), hi = lo + (tb - ta) * rng.uniform(0.0, 0.8);
    const control_detail::Span sp = control_detail::restrict(p0, c, tau0, ua, ub, pa, pb, lo, hi);
    ASSERT_GE(sp.ua, ua);
    ASSERT_LE(sp.ub, ub);
    restricted += sp.ua > ua || sp.ub < ub;
    const double tol = 1e-12 * (1.0 + std::abs(tb));
    for (int q = 0; q <= 2000; ++q) {
      const double u = q == 2000 ? ub : ua + (ub - ua) * q / 2000.0;
      const double tau = tau0 + at(u).integral;
      if (tau >= lo + tol && tau <= hi - tol) {
        ASSERT_GE(u, sp.ua) << "case " << i << " tau " << tau << " lo " << lo;
        ASSERT_LE(u, sp.ub) << "case " << i << " tau " << tau << " hi " << hi;
      }
    }
  }
  EXPECT_GT(restricted, static_cast<int>(test::sanitized(2000, 300)) / 8);  // measured: 430 of 2000
}

}  // namespace
}  // namespace rotrax
