// method c2: passes through the waypoints, omega and alpha continuous at interior knots, analytic
// omega / alpha / jerk against finite differences (both frames), end rules, signs, holds, tiny
// segments, and the rotation-vector kinematics at their singular points (r = 0, the series /
// closed-form switch at |r| = 1, |r| near pi). Seeded: ROTRAX_TEST_SEED, ROTRAX_TEST_COUNT.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "rotrax/math/rotation.hpp"
#include "rotrax/plan/c2_spline.hpp"
#include "rotrax/plan/trajectory.hpp"

namespace rotrax {
namespace {

constexpr double kPi = std::numbers::pi;

std::uint64_t env_or(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v != nullptr && *v != '\0' ? std::strtoull(v, nullptr, 10) : fallback;
}
std::uint64_t seed() { return env_or("ROTRAX_TEST_SEED", 20261212U); }
std::size_t count(std::size_t fallback) { return env_or("ROTRAX_TEST_COUNT", fallback); }

struct Case {
  std::vector<Eigen::Quaterniond> q;
  std::vector<double> t;
};

// A random walk with steps up to `step` [rad], random signs, durations in [0.2, 2] s.
Case random_case(std::mt19937_64& rng, std::size_t n, double step) {
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Case c;
  Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  double t = 3.0 * u(rng);
  for (std::size_t i = 0; i < n; ++i) {
    c.q.push_back(u(rng) < 0.5 ? q : Eigen::Quaterniond(-q.coeffs()));
    c.t.push_back(t);
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    q = q * from_rotvec(step * u(rng) * axis);
    t += 0.2 + 1.8 * u(rng);
  }
  return c;
}

double distance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) { return angular_distance(a, b); }

const Ends kEnds[] = {Ends::scipy, Ends::natural, Ends::rest};

TEST(C2Spline, passes_through_every_waypoint) {
  std::mt19937_64 rng(seed());
  const std::size_t n = count(200);
  double worst = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Case c = random_case(rng, 2 + k % 12, 2.5);
    for (Ends e : kEnds) {
      const Trajectory tr(Method::c2, c.q, c.t, e);
      for (std::size_t i = 0; i < c.q.size(); ++i) {
        worst = std::max(worst, distance(tr.at(c.t[i] - c.t[0]).q, c.q[i]));
        if (i > 0) worst = std::max(worst, distance(tr.segment_state(i - 1, 1.0).q, c.q[i]));
      }
    }
  }
  EXPECT_LE(worst, 1e-12) << "seed " << seed();
}

// orientation(t) at and past the end is the last waypoint (it once indexed the bezier segments,
// which a c2 trajectory does not have: a read before its segment array, found by ASan).
TEST(C2Spline, orientation_at_and_past_the_end_is_the_last_waypoint) {
  std::mt19937_64 rng(seed());
  for (std::size_t k = 0; k < count(50); ++k) {
    const Case c = random_case(rng, 2 + k % 8, 2.5);
    for (Ends e : kEnds) {
      const Trajectory tr(Method::c2, c.q, c.t, e);
      EXPECT_LE(distance(tr.orientation(tr.duration()), c.q.back()), 1e-12) << "seed " << seed();
      EXPECT_LE(distance(tr.orientation(tr.duration() + 1.0), c.q.back()), 1e-12) << "seed " << seed();
    }
  }
}

// The jump of x between t - 1e-7 and t + 1e-7 at each interior knot (the measure),
// relative to the trajectory's peak |x|: raw, and with the smooth change 2e-7 dx/dt taken out
// (what is left is the discontinuity); and the exact one-sided limits (the segments' ends).
TEST(C2Spline, omega_and_alpha_are_continuous_at_interior_waypoints) {
  std::mt19937_64 rng(seed() + 1);
  const std::size_t n = count(200);
  double raw_w = 0.0, raw_a = 0.0, jump_w = 0.0, jump_a = 0.0, exact_w = 0.0, exact_a = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const Case c = random_case(rng, 3 + k % 10, 2.0);
    for (Ends e : kEnds) {
      const Trajectory tr(Method::c2, c.q, c.t, e);
      double peak_w = 0.0, peak_a = 0.0;
      for (std::size_t i = 0; i + 1 < c.q.size(); ++i) {
        for (int j = 0; j <= 8; ++j) {
          const State s = tr.segment_state(i, j / 8.0);
          peak_w = std::max(peak_w, s.omega.norm());
          peak_a = std::max(peak_a, s.alpha.norm());
        }
      }
      for (std::size_t i = 1; i + 1 < c.q.size(); ++i) {
        const double t = tr.knot_times()[i], d = 1e-7;
        const State a = tr.at(t - d), b = tr.at(t + d), m = tr.at(t);
        raw_w = std::max(raw_w, (b.omega - a.omega).norm() / peak_w);
        raw_a = std::max(raw_a, (b.alpha - a.alpha).norm() / peak_a);
        const State l = tr.segment_state(i - 1, 1.0), r = tr.segment_state(i, 0.0);
        // The jerk jumps at a knot (C2, not C3): the smooth change of alpha is d (jerk_left + jerk_right).
        jump_w = std::max(jump_w, (b.omega - a.omega - 2.0 * d * m.alpha).norm() / peak_w);
        jump_a = std::max(jump_a, (b.alpha - a.alpha - d * (l.jerk + r.jerk)).norm() / peak_a);
        exact_w = std::max(exact_w, (l.omega - r.omega).norm() / peak_w);
        exact_a = std::max(exact_a, (l.alpha - r.alpha).norm() / peak_a);
      }
    }
  }
  std::printf(
      "c2 continuity (relative to the peak): raw change over +-1e-7 s omega %.3g alpha %.3g; "
      "less the smooth change omega %.3g alpha %.3g; exact limits omega %.3g alpha %.3g\n",
      raw_w, raw_a, jump_w, jump_a, exact_w, exact_a);
  EXPECT_LE(raw_w, 1e-5) << "seed " << seed();  // includes the smooth change 2e-7 s x |alpha|
  EXPECT_LE(jump_w, 1e-6) << "seed " << seed();
  EXPECT_LE(jump_a, 1e-6) << "seed " << seed();
  EXPECT_LE(exact_w, 1e-9) << "seed " << seed();
  EXPECT_LE(exact_a, 1e-9) << "seed " << seed();
}

// omega = 2 dq/dt q^* (world) or 2 q^* dq/dt (body), by central differences of the orientation.
Eigen::Vector3d fd_omega(const Trajectory& tr, double t, double h, Frame f) {
  Eigen::Quaterniond a = tr.at(t - h).q, b = tr.at(t + h).q, q = tr.at(t).q;
  if (a.dot(q) < 0.0) a.coeffs() = -a.coeffs();
  if (b.dot(q) < 0.0) b.coeffs() = -b.coeffs();
  const Eigen::Quaterniond dq((b.coeffs() - a.coeffs()) / (2.0 * h));
  return 2.0 * (f == Frame::world ? (dq * q.conjugate()).vec() : (q.conjugate() * dq).vec());
}

TEST(C2Spline, omega_alpha_jerk_match_finite_differences_in_both_frames) {
  std::mt19937_64 rng(seed() + 2);
  const std::size_t n = count(200) / 4 + 1;
  const double h = 1e-5;
  double worst[3] = {0, 0, 0};
  for (std::size_t k = 0; k < n; ++k) {
    const Case c = random_case(rng, 2 + k % 8, 2.5);
    for (Ends e : kEnds) {
      const Trajectory tr(Method::c2, c.q, c.t, e);
      for (Frame f : {Frame::world, Frame::body}) {
        double scale[3] = {1e-3, 1e-3, 1e-3};
        double err[3] = {0, 0, 0};
        for (std::size_t i = 0; i < tr.segment_count(); ++i) {
          const double t0 = tr.knot_times()[i], t1 = tr.knot_times()[i + 1];
          for (int j = 1; j < 8; ++j) {
            const double t = t0 + (t1 - t0) * j / 8.0;
            const State s = tr.at(t, f), sm = tr.at(t - h, f), sp = tr.at(t + h, f);
            Eigen::Vector3d fd_alpha = (sp.omega - sm.omega) / (2.0 * h);
            Eigen::Vector3d fd_jerk = (sp.alpha - sm.alpha) / (2.0 * h);
            if (f == Frame::body) {
              // body alpha = d(omega_b)/dt; body jerk = R^T d(alpha_w)/dt = d(alpha_b)/dt + omega_b x alpha_b.
              fd_jerk += s.omega.cross(s.alpha);
            }
            err[0] = std::max(err[0], (s.omega - fd_omega(tr, t, h, f)).norm());
            err[1] = std::max(err[1], (s.alpha - fd_alpha).norm());
            err[2] = std::max(err[2], (s.jerk - fd_jerk).norm());
            scale[0] = std::max(scale[0], s.omega.norm());
            scale[1] = std::max(scale[1], s.alpha.norm());
            scale[2] = std::max(scale[2], s.jerk.norm());
          }
        }
        for (int d = 0; d < 3; ++d) worst[d] = std::max(worst[d], err[d] / scale[d]);
      }
    }
  }
  std::printf("c2 vs finite differences (relative to peak): omega %.3g alpha %.3g jerk %.3g\n", worst[0], worst[1],
              worst[2]);
  EXPECT_LE(worst[0], 1e-8);
  EXPECT_LE(worst[1], 1e-6);
  EXPECT_LE(worst[2], 1e-6);
}

TEST(C2Spline, rest_ends_start_and_stop_at_rest_natural_ends_have_zero_alpha_scipy_ends_use_chord_rates) {
  std::mt19937_64 rng(seed() + 3);
  const std::size_t n = count(200);
  for (std::size_t k = 0; k < n; ++k) {
    const Case c = random_case(rng, 2 + k % 9, 2.5);
    const Trajectory rest(Method::c2, c.q, c.t, Ends::rest);
    const Trajectory natural(Method::c2, c.q, c.t, Ends::natural);
    const Trajectory scipy(Method::c2, c.q, c.t, Ends::scipy);
    const double d = rest.duration();
    for (double t : {0.0, d}) {
      ASSERT_LE(rest.at(t).omega.norm(), 1e-12) << "case " << k << " t " << t;
      ASSERT_LE(rest.at(t).alpha.norm(), 1e-12) << "case " << k << " t " << t;
      ASSERT_LE(natural.at(t).alpha.norm(), 1e-12 * (1.0 + natural.at(t).omega.squaredNorm())) << "case " << k;
    }
    // Chord rate rotvec(q_0^* q_1) / dt: body frame at the start, and at the end in the body frame too
    // (the rotation vector of a segment is the same in the frames of both of its ends).
    const auto chord = [&](std::size_t i) {
      Eigen::Quaterniond dq = c.q[i].conjugate() * c.q[i + 1];
      return Eigen::Vector3d(to_rotvec(dq) / (c.t[i + 1] - c.t[i]));
    };
    const std::size_t last = c.q.size() - 2;
    EXPECT_LE((scipy.at(0.0, Frame::body).omega - chord(0)).norm(), 1e-12 * (1.0 + chord(0).norm()));
    EXPECT_LE((scipy.at(d, Frame::body).omega - chord(last)).norm(), 1e-12 * (1.0 + chord(last).norm()));
  }
  // lecture means scipy for c2.
  const Case c = random_case(rng, 6, 1.0);
  const Trajectory lecture(Method::c2, c.q, c.t, Ends::lecture), scipy(Method::c2, c.q, c.t, Ends::scipy);
  EXPECT_EQ((lecture.at(1.234).omega - scipy.at(1.234).omega).norm(), 0.0);
}

TEST(C2Spline, waypoint_signs_do_not_matter) {
  std::mt19937_64 rng(seed() + 4);
  for (std::size_t k = 0; k < 50; ++k) {
    Case c = random_case(rng, 7, 2.0);
    const Trajectory a(Method::c2, c.q, c.t, Ends::natural);
    for (auto& q : c.q) {
      if (rng() % 2) q.coeffs() = -q.coeffs();
    }
    const Trajectory b(Method::c2, c.q, c.t, Ends::natural);
    for (double t = 0.0; t <= a.duration(); t += a.duration() / 97.0) {
      EXPECT_LE(distance(a.at(t).q, b.at(t).q), 1e-13);
      EXPECT_LE((a.at(t).jerk - b.at(t).jerk).norm(), 1e-9 * (1.0 + a.at(t).jerk.norm()));
    }
    // The sampled quaternion is sign continuous.
    Eigen::Quaterniond prev = b.at(0.0).q;
    for (double t = 0.0; t <= b.duration(); t += 1e-3) {
      const Eigen::Quaterniond q = b.at(t).q;
      ASSERT_GT(prev.dot(q), 0.9) << "t " << t;
      prev = q;
    }
  }
}

// c2::build's guess (the planner passes its model's rates): started from the converged rates
// with 1e-3 relative errors it needs one factorization instead of two or more and converges to the
// same spline; a guess without one entry per knot is ignored (the same build to the bit).
TEST(C2Spline, a_close_guess_of_the_rates_builds_the_same_spline_with_one_factorization) {
  std::mt19937_64 rng(seed() + 9);
  std::uniform_real_distribution<double> e(-1e-3, 1e-3);
  const c2::EndRule rules[] = {c2::EndRule::chord, c2::EndRule::natural, c2::EndRule::rest};
  for (std::size_t k = 0; k < 30; ++k) {
    Case c = random_case(rng, 3 + k * 7, 0.6);
    for (std::size_t i = 1; i < c.q.size(); ++i) {
      if (c.q[i - 1].dot(c.q[i]) < 0.0) c.q[i].coeffs() = -c.q[i].coeffs();
    }
    const c2::EndRule rule = rules[k % 3];
    c2::BuildReport cold;
    const std::vector<c2::Segment> a = c2::build(c.q, c.t, rule, &cold);
    const std::size_t n = a.size();
    std::vector<Eigen::Vector3d> w(n + 1);  // the knots' body-frame rates, a little off
    for (std::size_t i = 0; i <= n; ++i) {
      w[i] = i < n ? c2::evaluate(a[i], 0.0).omega : c2::evaluate(a[n - 1], 1.0).omega;
      w[i] = w[i].cwiseProduct(Eigen::Vector3d(1.0 + e(rng), 1.0 + e(rng), 1.0 + e(rng)));
    }
    c2::BuildReport warm;
    const std::vector<c2::Segment> b = c2::build(c.q, c.t, rule, &warm, &w);
    EXPECT_EQ(warm.factorizations, 1) << "case " << k << " (cold: " << cold.factorizations << ")";
    EXPECT_LE(warm.factorizations, cold.factorizations) << "case " << k;
    ASSERT_EQ(b.size(), n);
    double scale = 0.0, diff = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < 5; ++j) {
        scale = std::max(scale, a[i].c[j].norm());
        diff = std::max(diff, (a[i].c[j] - b[i].c[j]).norm());
      }
    }
    EXPECT_LE(diff, 1e-11 * scale) << "case " << k;
    // A guess of the wrong size is ignored.
    w.pop_back();
    c2::BuildReport ignored;
    const std::vector<c2::Segment> d = c2::build(c.q, c.t, rule, &ignored, &w);
    EXPECT_EQ(ignored.factorizations, cold.factorizations);
    EXPECT_EQ(ignored.iterations, cold.iterations);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < 5; ++j) EXPECT_EQ(d[i].c[j], a[i].c[j]) << "case " << k;
    }
  }
}

TEST(C2Spline, holds_and_tiny_segments_are_valid) {
  const Eigen::Quaterniond a = from_rotvec(Eigen::Vector3d(0.3, -0.2, 0.1));
  const Eigen::Quaterniond b = from_rotvec(Eigen::Vector3d(0.3, -0.2, 0.1 + 1e-9));
  const Eigen::Quaterniond c = from_rotvec(Eigen::Vector3d(1.2, 0.4, -0.5));
  const std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity(), a, a, b, c, c,
                                          Eigen::Quaterniond::Identity()};
  const std::vector<double> t{0.0, 1.0, 2.0, 2.000001, 3.0, 3.5, 5.0};
  for (Ends e : kEnds) {
    const Trajectory tr(Method::c2, q, t, e);
    for (std::size_t i = 0; i < q.size(); ++i) EXPECT_LE(distance(tr.at(t[i]).q, q[i]), 1e-12);
    for (double s = 0.0; s <= 5.0; s += 1e-4) {
      const State st = tr.at(s);
      ASSERT_TRUE(st.q.coeffs().allFinite() && st.omega.allFinite() && st.alpha.allFinite() && st.jerk.allFinite())
          << "t " << s;
      ASSERT_NEAR(st.q.norm(), 1.0, 1e-12);
    }
  }
}

// rotvec_motion against finite differences of exp(r(t)) at the singular points: r(t) a cubic
// through r0 with |r0| = 0, 1e-9, 1e-5, 0.999, 1, 1.001 (the branch switch), pi - 1e-6, pi, pi + 0.3.
TEST(C2Spline, rotation_vector_kinematics_at_singular_points) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.36, -0.48, 0.8);
  const Eigen::Vector3d v(0.7, 0.2, -0.4), vd(-0.3, 0.9, 0.1), vdd(0.5, -0.6, 0.8);
  const auto r_at = [&](const Eigen::Vector3d& r0, double t) -> Eigen::Vector3d {
    return r0 + t * v + 0.5 * t * t * vd + t * t * t / 6.0 * vdd;
  };
  for (double n : {0.0, 1e-9, 1e-5, 0.999, 1.0, 1.001, kPi - 1e-6, kPi, kPi + 0.3}) {
    const Eigen::Vector3d r0 = n * axis;
    const c2::Motion m = c2::rotvec_motion(r0, v, vd, vdd);
    // omega by differencing the orientation exp(r(t)) (body frame: 2 q^* dq/dt).
    const double h = 1e-5;
    const auto body_omega = [&](double t) -> Eigen::Vector3d {
      const Eigen::Quaterniond a = from_rotvec(r_at(r0, t - h)), b = from_rotvec(r_at(r0, t + h));
      Eigen::Quaterniond q = from_rotvec(r_at(r0, t)), bb = b, aa = a;
      if (aa.dot(q) < 0) aa.coeffs() = -aa.coeffs();
      if (bb.dot(q) < 0) bb.coeffs() = -bb.coeffs();
      return 2.0 * (q.conjugate() * Eigen::Quaterniond((bb.coeffs() - aa.coeffs()) / (2 * h))).vec();
    };
    EXPECT_LE((m.omega - body_omega(0.0)).norm(), 1e-9) << "|r| " << n;
    // alpha and jerk from the analytic omega / alpha along the curve.
    const double k = 1e-4;
    const auto motion_at = [&](double t) {
      return c2::rotvec_motion(r_at(r0, t), v + t * vd + 0.5 * t * t * vdd, vd + t * vdd, vdd);
    };
    const c2::Motion mp = motion_at(k), mm = motion_at(-k);
    EXPECT_LE((m.alpha - (mp.omega - mm.omega) / (2 * k)).norm(), 1e-7) << "|r| " << n;
    const Eigen::Vector3d fd_jerk = (mp.alpha - mm.alpha) / (2 * k) + m.omega.cross(m.alpha);
    EXPECT_LE((m.jerk - fd_jerk).norm(), 1e-7) << "|r| " << n;
    // J_r A = I.
    EXPECT_LE((c2::right_jacobian(r0) * c2::right_jacobian_inverse(r0) - Eigen::Matrix3d::Identity()).norm(), 1e-12)
        << "|r| " << n;
  }
}

// The sampling kernel (c2::evaluate: the quaternion form exp(r) = (C, S r) in world axes, series
// below |r| = pi, closed forms above) against rotvec_motion (the rotation-vector kinematics, checked
// against finite differences above) on a segment with r(1) = r0 and random rates, at the singular
// and switching points |r| = 0, 1e-9, near 1, near pi (both sides of the switch), far beyond pi, and
// at random |r| in [0, 4).
TEST(C2Spline, sampling_kernel_matches_the_rotation_vector_kinematics_at_singular_points) {
  std::mt19937_64 rng(seed());
  std::normal_distribution<double> g;
  // r(u) = sum c_k u^(k+1) with c_4 = 0, and r and its first three derivatives given at u = 1 (h = 1 s).
  Eigen::Matrix4d a;
  a << 1, 1, 1, 1, 1, 2, 3, 4, 0, 2, 6, 12, 0, 0, 6, 24;
  const Eigen::Matrix4d inv = a.inverse();
  double worst = 0.0;
  const auto check = [&](double norm) {
    const Eigen::Vector3d axis = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const Eigen::Vector3d r = norm * axis, v(g(rng), g(rng), g(rng)), vd(g(rng), g(rng), g(rng)),
                          vdd(g(rng), g(rng), g(rng));
    c2::Segment s;
    s.base = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
    for (int k = 0; k < 4; ++k) s.c[k] = inv(k, 0) * r + inv(k, 1) * v + inv(k, 2) * vd + inv(k, 3) * vdd;
    s.c[4].setZero();  // Eigen's vectors are not zeroed by value-initialization
    s.h = 1.0;
    const c2::Motion m = c2::evaluate(s, 1.0);
    const Eigen::Matrix3d rt = s.base.toRotationMatrix().transpose();
    const c2::Motion ref = c2::rotvec_motion(rt * r, rt * v, rt * vd, rt * vdd);
    const Eigen::Quaterniond q = from_rotvec(r) * s.base;
    EXPECT_LE(std::min((m.q.coeffs() - q.coeffs()).norm(), (m.q.coeffs() + q.coeffs()).norm()), 1e-14) << norm;
    const double e = std::max({(m.omega - ref.omega).norm() / (1.0 + ref.omega.norm()),
                               (m.alpha - ref.alpha).norm() / (1.0 + ref.alpha.norm()),
                               (m.jerk - ref.jerk).norm() / (1.0 + ref.jerk.norm())});
    EXPECT_LE(e, 1e-12) << "|r| " << norm << " seed " << seed();
    worst = std::max(worst, e);
  };
  const double above = std::nextafter(kPi, 4.0);  // the switch is at x = pi^2
  for (double n : {0.0, 1e-9, 1e-5, 0.999, 1.0, 1.001, kPi - 1e-6, kPi, above, kPi + 1e-6, kPi + 0.3, 4.0, 10.0}) {
    for (int i = 0; i < 20; ++i) check(n);
  }
  std::uniform_real_distribution<double> norm(0.0, 4.0);
  for (std::size_t i = 0, n = count(200); i < n; ++i) check(norm(rng));
  std::printf("sampling kernel vs rotvec_motion: worst relative difference %.3g\n", worst);
}

TEST(C2Spline, bezier_refuses_c2_only_end_rules) {
  const std::vector<Eigen::Quaterniond> q{Eigen::Quaterniond::Identity(), from_rotvec(Eigen::Vector3d(0.5, 0, 0)),
                                          from_rotvec(Eigen::Vector3d(0.5, 0.5, 0))};
  EXPECT_THROW(Trajectory(Method::bezier, q, {0.0, 1.0, 2.0}, Ends::natural), std::invalid_argument);
  EXPECT_THROW(Trajectory(Method::bezier, q, {0.0, 1.0, 2.0}, Ends::scipy), std::invalid_argument);
}

TEST(C2Spline, a_single_rest_segment_is_the_quintic_along_the_arc) {
  const Eigen::Vector3d rho(0.4, -1.1, 0.7);
  const Trajectory tr(Method::c2, {Eigen::Quaterniond::Identity(), from_rotvec(rho)}, {0.0, 2.0}, Ends::rest);
  for (double u : {0.1, 0.37, 0.5, 0.9}) {
    const double s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    EXPECT_LE(distance(tr.at(2.0 * u).q, from_rotvec(s * rho)), 1e-14);
  }
}

}  // namespace
}  // namespace rotrax
