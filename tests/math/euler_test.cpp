// Tests of the 24 Euler conventions: scipy's rows in tests/data/euler24.csv, and properties over
// all conventions (parameterized): agreement with products of elemental matrices written out
// here (tests/data/README.md), round trips, output ranges, gimbal lock and near-lock, the
// nearest-to-previous decomposition, and the rate Jacobian against a central difference.
#include "rotrax/math/euler.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace rotrax {
namespace {

constexpr double pi = std::numbers::pi;

// Right-handed elemental rotations, as in the reference README.
Eigen::Matrix3d elemental(Axis a, double t) {
  const double c = std::cos(t);
  const double s = std::sin(t);
  Eigen::Matrix3d r;
  switch (a) {
    case Axis::X: r << 1, 0, 0, 0, c, -s, 0, s, c; break;
    case Axis::Y: r << c, 0, s, 0, 1, 0, -s, 0, c; break;
    default: r << c, -s, 0, s, c, 0, 0, 0, 1; break;
  }
  return r;
}

// Static axes abc: R = R_c(a3) R_b(a2) R_a(a1); rotating axes ABC: R = R_A(a1) R_B(a2) R_C(a3).
Eigen::Matrix3d product(const Eigen::Vector3d& a, EulerConvention c) {
  const Eigen::Matrix3d r1 = elemental(c.axes[0], a[0]);
  const Eigen::Matrix3d r2 = elemental(c.axes[1], a[1]);
  const Eigen::Matrix3d r3 = elemental(c.axes[2], a[2]);
  return c.frame == AxesFrame::Static ? Eigen::Matrix3d(r3 * r2 * r1) : Eigen::Matrix3d(r1 * r2 * r3);
}

// Quaternion -> matrix written out (Hamilton, unit q).
Eigen::Matrix3d matrix_of(const Eigen::Quaterniond& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  Eigen::Matrix3d r;
  r << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
      2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
      2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  return r;
}

double max_abs(const Eigen::Matrix3d& m) { return m.cwiseAbs().maxCoeff(); }

double sign_free_error(const Eigen::Quaterniond& q, const Eigen::Quaterniond& p) {
  return std::min((q.coeffs() - p.coeffs()).cwiseAbs().maxCoeff(), (q.coeffs() + p.coeffs()).cwiseAbs().maxCoeff());
}

// Distance of the middle angle from its singular value(s) [rad].
double lock_distance(double a2, EulerConvention c) {
  return c.proper() ? std::min(std::abs(a2), std::abs(pi - a2)) : std::abs(0.5 * pi - std::abs(a2));
}

double singular_middle(EulerConvention c, int which) {
  if (c.proper()) {
    return which == 0 ? 0.0 : pi;
  }
  return which == 0 ? 0.5 * pi : -0.5 * pi;
}

void expect_in_ranges(const Eigen::Vector3d& a, EulerConvention c) {
  EXPECT_GE(a[0], -pi);
  EXPECT_LE(a[0], pi);
  EXPECT_GE(a[2], -pi);
  EXPECT_LE(a[2], pi);
  if (c.proper()) {
    EXPECT_GE(a[1], 0.0);
    EXPECT_LE(a[1], pi);
  } else {
    EXPECT_GE(a[1], -0.5 * pi);
    EXPECT_LE(a[1], 0.5 * pi);
  }
}

// ---- scipy reference rows --------------------------------------------------------------------

TEST(EulerReference, every_row_of_euler24_agrees_with_scipy) {
  const test::CsvTable t(test::data_path("euler24.csv"));
  ASSERT_EQ(t.size(), 1488U);
  std::size_t random_rows = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const std::string& kase = t.text(i, "case");
    SCOPED_TRACE("euler24.csv data row " + std::to_string(i + 1) + " " + t.text(i, "convention") + " " + kase);
    const std::optional<EulerConvention> c = EulerConvention::parse(t.text(i, "convention"));
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->frame, t.text(i, "frame") == "extrinsic" ? AxesFrame::Static : AxesFrame::Rotating);
    const Eigen::Vector3d in(t.number(i, "a1"), t.number(i, "a2"), t.number(i, "a3"));
    const Eigen::Vector3d back(t.number(i, "back1"), t.number(i, "back2"), t.number(i, "back3"));
    const Eigen::Quaterniond q = t.quat(i, "q");
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) {
        r(a, b) = t.number(i, std::string("r") + std::to_string(a) + std::to_string(b));
      }
    }
    EXPECT_LT(sign_free_error(from_euler(in, *c), q), 2e-15);
    EXPECT_LT(max_abs(euler_to_matrix(in, *c) - r), 2e-15);

    const EulerAngles out = to_euler(q, *c);
    ASSERT_TRUE(out.angles.allFinite());
    expect_in_ranges(out.angles, *c);
    if (kase == "random" || kase == "wide") {
      random_rows += kase == "random" ? 1 : 0;
      EXPECT_FALSE(out.gimbal_lock);
      EXPECT_LT((out.angles - back).cwiseAbs().maxCoeff(), 1e-12) << out.angles.transpose();
    } else if (kase == "gimbal_exact") {
      EXPECT_TRUE(out.gimbal_lock);
      EXPECT_EQ(out.angles[2], 0.0);
      EXPECT_LT(max_abs(product(out.angles, *c) - r), 1e-7);
      EXPECT_LT(max_abs(product(out.angles, *c) - r), 1e-14);  // ours is exact at lock
    } else {
      ASSERT_EQ(kase, "gimbal_near");
      EXPECT_FALSE(out.gimbal_lock);
      // Near lock the a1/a3 split is conditioned like 1 / distance: ~1e-16 / 1e-6 [rad].
      const double tol = 1e-15 / lock_distance(in[1], *c);
      EXPECT_LT((out.angles - in).cwiseAbs().maxCoeff(), tol) << out.angles.transpose();
      EXPECT_LT(max_abs(product(out.angles, *c) - r), 2e-15);
    }
  }
  EXPECT_EQ(random_rows, 1200U);
}

// ---- names --------------------------------------------------------------------------------

TEST(EulerConventionNames, all_24_are_distinct_and_round_trip_through_their_names) {
  const auto& all = EulerConvention::all();
  for (std::size_t n = 0; n < all.size(); ++n) {
    EXPECT_EQ(EulerConvention::parse(all[n].name()), all[n]);
    for (std::size_t m = 0; m < n; ++m) {
      EXPECT_FALSE(all[n] == all[m]);
    }
  }
  EXPECT_EQ(all[1].name(), "xyz");
  EXPECT_EQ(all[12 + 11].name(), "ZYZ");
}

TEST(EulerConventionNames, spelled_out_forms_are_accepted) {
  const EulerConvention xyz_static{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Static};
  const EulerConvention xyz_rotating{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Rotating};
  for (const char* s : {"xyz", "xyz static", "XYZ static", "static xyz", "extrinsic xyz", "xyz-extrinsic", " xyz "}) {
    EXPECT_EQ(EulerConvention::parse(s), xyz_static) << s;
  }
  for (const char* s : {"XYZ", "XYZ rotating", "rotating-xyz", "intrinsic XYZ", "Intrinsic xyz", "xyz_rotating"}) {
    EXPECT_EQ(EulerConvention::parse(s), xyz_rotating) << s;
  }
  for (const char* s : {"", "xy", "xyzz", "xYz", "xxy", "xyy", "abc", "xyz sideways", "static", "static static"}) {
    EXPECT_FALSE(EulerConvention::parse(s).has_value()) << s;
  }
  EXPECT_TRUE(EulerConvention::parse("zxz")->proper());
  EXPECT_TRUE(EulerConvention::parse("ZXY")->tait_bryan());
}

// ---- properties over all 24 conventions -----------------------------------------------------

class EulerAll : public ::testing::TestWithParam<EulerConvention> {};

TEST_P(EulerAll, from_euler_and_matrix_agree_with_the_elemental_product) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t n = 0; n < test::Random::count(200); ++n) {
    const Eigen::Vector3d a(rng.uniform(-7, 7), rng.uniform(-7, 7), rng.uniform(-7, 7));
    const Eigen::Matrix3d expected = product(a, c);
    EXPECT_LT(max_abs(euler_to_matrix(a, c) - expected), 2e-15);
    EXPECT_LT(max_abs(matrix_of(from_euler(a, c)) - expected), 3e-15);
    EXPECT_NEAR(from_euler(a, c).norm(), 1.0, 1e-15);
  }
}

TEST_P(EulerAll, decomposition_round_trips_random_rotations_within_the_output_ranges) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t n = 0; n < test::Random::count(300); ++n) {
    const Eigen::Quaterniond q = rng.rotation();
    const EulerAngles e = to_euler(q, c);
    ASSERT_TRUE(e.angles.allFinite());
    expect_in_ranges(e.angles, c);
    EXPECT_LT(max_abs(product(e.angles, c) - matrix_of(q)), e.gimbal_lock ? 1e-6 : 2e-14);
  }
}

TEST_P(EulerAll, angles_inside_the_ranges_come_back_unchanged) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  const double lo = c.proper() ? 0.0 : -0.5 * pi;
  const double hi = c.proper() ? pi : 0.5 * pi;
  for (std::size_t n = 0; n < test::Random::count(300); ++n) {
    const Eigen::Vector3d a(rng.uniform(-pi, pi), rng.uniform(lo, hi), rng.uniform(-pi, pi));
    const double dist = lock_distance(a[1], c);
    if (dist < 1e-4) {
      continue;
    }
    const EulerAngles e = to_euler(from_euler(a, c), c);
    EXPECT_FALSE(e.gimbal_lock);
    EXPECT_LT((e.angles - a).cwiseAbs().maxCoeff(), 1e-15 / dist + 4e-15) << a.transpose();
  }
}

TEST_P(EulerAll, gimbal_lock_is_flagged_with_a3_zero_and_a1_carrying_the_rotation) {
  const EulerConvention c = GetParam();
  for (int which = 0; which < 2; ++which) {
    for (const double a1 : {-3.0, -0.4, 0.0, 1.3, 3.1}) {
      for (const double a3 : {-2.5, 0.0, 0.7, 3.14}) {
        const Eigen::Vector3d a(a1, singular_middle(c, which), a3);
        const Eigen::Quaterniond q = from_euler(a, c);
        const EulerAngles e = to_euler(q, c);
        SCOPED_TRACE(a.transpose());
        ASSERT_TRUE(e.angles.allFinite());
        EXPECT_TRUE(e.gimbal_lock);
        EXPECT_EQ(e.angles[2], 0.0);
        expect_in_ranges(e.angles, c);
        EXPECT_NEAR(e.angles[1], a[1], 1e-7);
        EXPECT_LT(max_abs(product(e.angles, c) - product(a, c)), 1e-14);
      }
    }
  }
}

TEST_P(EulerAll, near_lock_angles_are_recovered_and_not_flagged) {
  const EulerConvention c = GetParam();
  for (int which = 0; which < 2; ++which) {
    const double s = singular_middle(c, which);
    const double inward = (c.proper() ? (which == 0 ? 1.0 : -1.0) : (which == 0 ? -1.0 : 1.0));
    for (const double dist : {1e-3, 1e-6, 2e-7}) {
      const Eigen::Vector3d a(0.9, s + inward * dist, -2.2);
      const EulerAngles e = to_euler(from_euler(a, c), c);
      SCOPED_TRACE(dist);
      EXPECT_FALSE(e.gimbal_lock);
      EXPECT_LT((e.angles - a).cwiseAbs().maxCoeff(), 2e-15 / dist);
      EXPECT_LT(max_abs(product(e.angles, c) - product(a, c)), 2e-15);
    }
    // Inside the 1e-7 [rad] lock band: flagged, rotation kept to the band's width.
    const Eigen::Vector3d a(0.9, s + inward * 5e-8, -2.2);
    const EulerAngles e = to_euler(from_euler(a, c), c);
    EXPECT_TRUE(e.gimbal_lock);
    EXPECT_EQ(e.angles[2], 0.0);
    EXPECT_LT(max_abs(product(e.angles, c) - product(a, c)), 1e-7);
  }
}

TEST_P(EulerAll, singular_quaternions_decompose_without_nan) {
  const EulerConvention c = GetParam();
  const double r = std::sqrt(0.5);
  const std::vector<Eigen::Quaterniond> qs{
      {1, 0, 0, 0},           {-1, 0, 0, 0},        {0, 1, 0, 0},
      {0, 0, 1, 0},           {0, 0, 0, 1},         {0, r, r, 0},
      {0, r, 0, -r},          {r, r, 0, 0},         {r, 0, -r, 0},
      {r, 0, 0, r},           {-r, 0, r, 0},        {0.5, 0.5, 0.5, 0.5},
      {0.5, -0.5, 0.5, -0.5}, {1e-17, 0.6, 0, 0.8}, {-std::cos(1e-9), 0, std::sin(1e-9), 0}};
  for (const Eigen::Quaterniond& q : qs) {
    SCOPED_TRACE(q.coeffs().transpose());
    const EulerAngles e = to_euler(q, c);
    ASSERT_TRUE(e.angles.allFinite());
    expect_in_ranges(e.angles, c);
    // Inside the 1e-7 [rad] lock band a3 = 0 costs up to ~1e-7 in the matrix.
    EXPECT_LT(max_abs(product(e.angles, c) - matrix_of(q.normalized())), e.gimbal_lock ? 2e-7 : 1e-14);
  }
}

// Brute force over the two equivalent triples and 2 pi shifts of each angle.
Eigen::Vector3d nearest_by_search(const Eigen::Vector3d& a, EulerConvention c, const Eigen::Vector3d& p) {
  Eigen::Vector3d best = a;
  double best_d = 1e300;
  const Eigen::Vector3d other(a[0] + pi, c.proper() ? -a[1] : pi - a[1], a[2] + pi);
  for (const Eigen::Vector3d& base : {a, other}) {
    for (int i = -3; i <= 3; ++i) {
      for (int j = -3; j <= 3; ++j) {
        for (int k = -3; k <= 3; ++k) {
          const Eigen::Vector3d cand = base + 2 * pi * Eigen::Vector3d(i, j, k);
          if ((cand - p).norm() < best_d) {
            best_d = (cand - p).norm();
            best = cand;
          }
        }
      }
    }
  }
  return best;
}

TEST_P(EulerAll, nearest_decomposition_is_the_closest_equivalent_triple) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t n = 0; n < test::Random::count(200); ++n) {
    const Eigen::Quaterniond q = rng.rotation();
    const EulerAngles principal = to_euler(q, c);
    if (principal.gimbal_lock) {
      continue;
    }
    const Eigen::Vector3d p(rng.uniform(-10, 10), rng.uniform(-10, 10), rng.uniform(-10, 10));
    const EulerAngles e = to_euler(q, c, p);
    EXPECT_FALSE(e.gimbal_lock);
    EXPECT_LT(max_abs(product(e.angles, c) - matrix_of(q)), 1e-13);
    EXPECT_LT((e.angles - nearest_by_search(principal.angles, c, p)).norm(), 1e-12);
  }
}

TEST_P(EulerAll, nearest_decomposition_at_lock_splits_the_free_angle_towards_previous) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  for (std::size_t n = 0; n < test::Random::count(100); ++n) {
    const Eigen::Vector3d a(rng.uniform(-pi, pi), singular_middle(c, static_cast<int>(n % 2)), rng.uniform(-pi, pi));
    const Eigen::Matrix3d r = product(a, c);
    const Eigen::Vector3d p(rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(-8, 8));
    const EulerAngles e = to_euler(from_euler(a, c), c, p);
    EXPECT_TRUE(e.gimbal_lock);
    EXPECT_LT(max_abs(product(e.angles, c) - r), 1e-13);
    // No member of the lock family (a1 - s t, a3 + t), with s found here from the matrices,
    // shifted by 2 pi, is nearer to p.
    const double s = max_abs(product(Eigen::Vector3d(a[0] - 1.0, a[1], a[2] + 1.0), c) - r) < 1e-12 ? 1.0 : -1.0;
    ASSERT_LT(max_abs(product(Eigen::Vector3d(a[0] - s * 0.3, a[1], a[2] + 0.3), c) - r), 1e-12);
    const double got = (e.angles - p).norm();
    for (int m = 0; m < 200; ++m) {
      const double t = rng.uniform(-12, 12);
      Eigen::Vector3d cand(a[0] - s * t, a[1], a[2] + t);
      cand = nearest_by_search(cand, c, p);
      EXPECT_LE(got, (cand - p).norm() + 1e-12);
    }
  }
}

TEST_P(EulerAll, nearest_decomposition_is_continuous_through_lock_and_wraps) {
  const EulerConvention c = GetParam();
  // A smooth path whose middle angle crosses the singular value and whose outer angles run past
  // +-pi; the true angles are a continuous preimage, the tracked ones must not jump.
  const double s = singular_middle(c, 0);
  Eigen::Vector3d prev = to_euler(from_euler(Eigen::Vector3d(2.0, s - 0.2, -2.0), c), c).angles;
  prev = to_euler(from_euler(Eigen::Vector3d(2.0, s - 0.2, -2.0), c), c, Eigen::Vector3d(2.0, s - 0.2, -2.0)).angles;
  const int steps = 400;
  double max_step = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double u = static_cast<double>(k) / steps;
    const Eigen::Vector3d truth(2.0 + 3.0 * u, s - 0.2 + 0.4 * u, -2.0 - 2.5 * u);
    const EulerAngles e = to_euler(from_euler(truth, c), c, prev);
    ASSERT_TRUE(e.angles.allFinite());
    EXPECT_LT(max_abs(product(e.angles, c) - product(truth, c)), 1e-6);
    max_step = std::max(max_step, (e.angles - prev).cwiseAbs().maxCoeff());
    prev = e.angles;
  }
  EXPECT_LT(max_step, 0.1);  // true steps are <= 3/400 per angle; a wrap would be ~2 pi
}

TEST_P(EulerAll, rate_jacobian_matches_a_central_difference_and_is_singular_at_lock) {
  const EulerConvention c = GetParam();
  test::Random rng;
  SCOPED_TRACE("seed " + std::to_string(rng.seed()));
  const double h = 1e-5;  // [s]
  for (std::size_t n = 0; n < test::Random::count(100); ++n) {
    const Eigen::Vector3d a(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-4, 4));
    const Eigen::Vector3d rates(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2));  // [rad/s]
    // dR/dt R^T = [omega]x (world frame)
    const Eigen::Matrix3d dr = (product(a + h * rates, c) - product(a - h * rates, c)) / (2 * h);
    const Eigen::Matrix3d w = dr * product(a, c).transpose();
    const Eigen::Vector3d omega(0.5 * (w(2, 1) - w(1, 2)), 0.5 * (w(0, 2) - w(2, 0)), 0.5 * (w(1, 0) - w(0, 1)));
    EXPECT_LT((euler_rate_jacobian(a, c) * rates - omega).cwiseAbs().maxCoeff(), 1e-8);
  }
  for (int which = 0; which < 2; ++which) {
    const Eigen::Vector3d a(0.3, singular_middle(c, which), -1.1);
    EXPECT_LT(std::abs(euler_rate_jacobian(a, c).determinant()), 1e-15);
  }
  EXPECT_GT(
      std::abs(euler_rate_jacobian(Eigen::Vector3d(0.3, singular_middle(c, 0) + (c.proper() ? 0.5 : -0.5), -1.1), c)
                   .determinant()),
      0.4);
}

INSTANTIATE_TEST_SUITE_P(All24, EulerAll, ::testing::ValuesIn(EulerConvention::all()), [](const auto& param_info) {
  const EulerConvention& c = param_info.param;
  return c.name() + (c.frame == AxesFrame::Static ? "_static" : "_rotating");
});

}  // namespace
}  // namespace rotrax
