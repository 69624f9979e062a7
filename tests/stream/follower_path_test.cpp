// The Taylor data of the path a followed stream's stop is planned and proved on
// (TargetFollower::jerk_stop: stream_detail::generator_path, follower_jerk_stop.cpp), checked
// directly against the generator's motion: on every piece of plan time [lo, hi] (middle m,
// e = tau - m) the proof (src/control/jerk_stop_proof.cpp) takes
//   |omega_p - (w + a e)| <= jseg e^2 / 2 + ew,   |alpha_p - (a + j e)| <= snap e^2 / 2 + ea,
//   |jerk_p - j| <= snap |e| + ej,
// with jseg and snap the certified |jerk| and |d jerk/dt| of the piece's box (Generator::jerk_box,
// Generator::bounds). Here omega, alpha and jerk of the generator in force (Generator::at) are
// sampled densely over every piece of the window a stop would take (its first: 3 x the 1-D minimal
// stop from the state there), at a stop every few ms of followed streams (straight and curved, the
// configurations of follow_test.cpp); each lies within its piece's expansion and remainder, each
// |jerk| within jseg and |alpha| within own_alpha, and the differences of the sampled jerk within
// snap. A followed stream's generator moves at a constant world jerk per piece (a line through the
// target, or the fallback's stop, brake and spin-up about fixed axes: measured, |alpha - (a + j e)|
// <= 1e-12: the chart plan is certified only on the line here; tried: wobbles down to 0.0005 rad,
// starts slightly across a moving target's line, all take the fallback), so only jseg is needed
// there; snap is checked as a bound (its remainder would be needed only where the chart plan
// curves). The expansion alone misses the omega samples by far more than its rounding allowance
// (checked too): a path whose remainders are dropped (jseg, or jseg and snap, 0) fails here.
#include "../../src/stream/follower_jerk_stop.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "../math/test_support.hpp"
#include "rotrax/control/time_scale.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/stream/target_follower.hpp"

namespace rotrax::stream {
namespace {

constexpr double kRate = 1000.0;
const Eigen::Vector3d kAxis = Eigen::Vector3d(0.2, 0.1, 1.0).normalized();

// The largest ratio seen of a check (<= 1: holds) and where.
struct Worst {
  double ratio = 0.0;
  std::string where;
  void see(double r, double tau0, double tau) {
    if (!(r <= ratio)) {
      ratio = r;
      std::ostringstream os;
      os << "path from " << tau0 << ", tau " << tau;
      where = os.str();
    }
  }
};

// The checks over the samples of every piece of `path`, built from plan time tau0 on the generator
// g whose t = 0 runs at plan time `origin`; kSamples intervals per piece.
struct Check {
  int samples = 0;
  Worst w_in, a_in, j_in, jseg_in, alpha_in, snap_in;  // each <= 1
  double w_miss = 0.0, a_miss = 0.0, j_miss = 0.0;     // the expansion alone's miss / its rounding allowance
  void path(const online::Generator& g, double origin, double tau0, const control_detail::Path& path) {
    for (std::size_t k = 0; k < path.count; ++k) {
      const control_detail::Piece& p = path.piece[k];
      // The jerk is one-sided at the pieces' ends (a switch may lie there): it is sampled a pad
      // inside, and not on a piece of at most two pads (two switches within rounding: the
      // neighbouring pieces hold that instant).
      const bool jerk_too = p.hi - p.lo > 2.0 * path.pad;
      Eigen::Vector3d jerk_prev = Eigen::Vector3d::Zero();
      double tau_prev = 0.0;
      for (int q = 0; q <= samples; ++q) {
        const double tau = q == samples ? p.hi : p.lo + (p.hi - p.lo) * q / samples;
        const double tj = std::clamp(tau, p.lo + path.pad, p.hi - path.pad);
        const State s = g.at(tau - origin);
        const double e = tau - p.m;
        // The sample's own rounding as the middle's (the piece's allowance): twice.
        const double tol_w = 2.0 * p.ew, tol_a = 2.0 * p.ea, tol_j = 2.0 * p.ej;
        const double dw = (s.omega - (p.w + p.a * e)).norm(), da = (s.alpha - (p.a + p.j * e)).norm();
        w_in.see(dw / (p.jseg * e * e / 2.0 + tol_w), tau0, tau);
        a_in.see(da / (p.snap * e * e / 2.0 + tol_a), tau0, tau);
        w_miss = std::max(w_miss, dw / tol_w);
        a_miss = std::max(a_miss, da / tol_a);
        // The box's certified |alpha| (the generator's own, to 1e-9 as the proof accepts it).
        alpha_in.see(s.alpha.norm() / (p.own_alpha * (1.0 + 1e-9) + tol_a), tau0, tau);
        if (!jerk_too) continue;
        const Eigen::Vector3d jerk = g.at(tj - origin).jerk;
        const double dj = (jerk - p.j).norm();
        j_in.see(dj / (p.snap * std::abs(tj - p.m) + tol_j), tau0, tj);
        j_miss = std::max(j_miss, dj / tol_j);
        jseg_in.see(jerk.norm() / (p.jseg * (1.0 + 1e-9) + tol_j), tau0, tj);
        // |jerk(b) - jerk(a)| <= (b - a) sup |d jerk/dt| (the mean value inequality).
        if (q > 0) snap_in.see((jerk - jerk_prev).norm() / (p.snap * (tj - tau_prev) + tol_j), tau0, tj);
        jerk_prev = jerk;
        tau_prev = tj;
      }
    }
  }
  void expect(const char* what) const {
    std::printf(
        "%s: sampled over expansion + remainder: omega %.3f, alpha %.3f, jerk %.3f; |jerk| / jseg %.3f, |alpha| / "
        "own_alpha %.3f, jerk differences / snap %.3f; the expansion alone misses by up to %.1e, %.1e, %.1e x its "
        "rounding allowance\n",
        what, w_in.ratio, a_in.ratio, j_in.ratio, jseg_in.ratio, alpha_in.ratio, snap_in.ratio, w_miss, a_miss, j_miss);
    EXPECT_LE(w_in.ratio, 1.0) << what << ", omega: " << w_in.where;
    EXPECT_LE(a_in.ratio, 1.0) << what << ", alpha: " << a_in.where;
    EXPECT_LE(j_in.ratio, 1.0) << what << ", jerk: " << j_in.where;
    EXPECT_LE(jseg_in.ratio, 1.0) << what << ", |jerk| over jseg: " << jseg_in.where;
    EXPECT_LE(alpha_in.ratio, 1.0) << what << ", |alpha| over own_alpha: " << alpha_in.where;
    EXPECT_LE(snap_in.ratio, 1.0) << what << ", jerk differences over snap: " << snap_in.where;
  }
};

// The window of plan time a stop from tau0 at the generator's state there takes first
// (control_detail::jerk_stop: kWindow = 3 x the 1-D minimal stop, s0 = 1).
double window_end(const State& st, double tau0, double a_max, double j_max) {
  const double w0 = st.omega.norm(), a0 = w0 > 0.0 ? st.omega.dot(st.alpha) / w0 : 0.0;
  return tau0 + 3.0 * minimal_stop_time(w0, a0, a_max, j_max) + 1e-9 * (1.0 + tau0);
}

TEST(FollowerPath, the_pieces_taylor_expansions_and_remainders_enclose_the_followed_generators_motion) {
  struct Stream {
    double v, a, j, speed, period, wobble;
  };
  Check check;
  check.samples = static_cast<int>(test::sanitized(12, 4));       // intervals per piece
  const int kEvery = static_cast<int>(test::sanitized(37, 61));   // [ms] between stops
  const int kRun = static_cast<int>(test::sanitized(2000, 900));  // [ms]
  int paths = 0;
  for (const Stream& l : {Stream{3.0, 10.0, 100.0, 0.5, 0.02, 1.0}, Stream{4.0, 40.0, 2000.0, 1.0, 0.033, 1.0},
                          Stream{3.0, 10.0, 100.0, 2.0, 0.02, 0.0}, Stream{4.0, 40.0, 2000.0, 2.0, 0.033, 0.0}}) {
    OnlineConfig config;
    config.max_angular_velocity = l.v;
    config.max_angular_acceleration = l.a;
    config.max_angular_jerk = l.j;
    TargetFollower f(config, SamplerOptions{kRate, EulerConvention{}, std::nullopt}, Eigen::Quaterniond::Identity());
    const auto wobbly = [&](double t) {
      return Eigen::Quaterniond(
          from_rotvec(l.wobble * Eigen::Vector3d(0.05 * std::sin(3.0 * t), 0.04 * std::cos(2.0 * t), 0.0)) *
          from_rotvec(kAxis * (l.speed * t)));
    };
    double next = 0.0, origin = 0.0;
    for (int n = 0; n < kRun; ++n) {
      const double t = n / kRate;
      if (t + 1e-9 >= next) {
        TargetLine line;
        line.kind = LineKind::orientation;
        line.q = wobbly(t);
        line.omega = kAxis * l.speed;  // the sweep's rate (not the wobble's: corrections across omega)
        const Setpoint due = f.at(t, nullptr);
        if (f.target(line, t, due)) origin = due.t;  // the generator piece in force starts there
        next += l.period;
      }
      if (n < 300 || n % kEvery != 0) continue;
      const online::Generator& g = f.generator();
      const State st = g.at(t - origin);
      // The generator and origin are the follower's own: its setpoint there is the generator's.
      ASSERT_LE((f.at(t, nullptr).omega - st.omega).norm(), 1e-12 * (1.0 + st.omega.norm())) << "at " << t;
      control_detail::Path path;
      ASSERT_TRUE(stream_detail::generator_path(g, origin, t, window_end(st, t, l.a, l.j), path)) << "at " << t;
      ++paths;
      check.path(g, origin, t, path);
    }
  }
  check.expect("followed streams");
  EXPECT_GT(check.w_miss, 1e3);  // jseg is needed on these paths
  EXPECT_GT(paths, static_cast<int>(test::sanitized(150, 20)));

  std::printf("%d paths of followed streams\n", paths);
}

}  // namespace
}  // namespace rotrax::stream
