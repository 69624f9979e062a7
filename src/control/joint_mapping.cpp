// Mount chain decomposition and joint rates (see joint_mapping.hpp).
// Rates: omega = J(a) da/dt (euler_rate_jacobian). For rotating axes (A, B, C), R = R_A(a1) R_B(a2) R_C(a3):
//   omega = da1 e_A + da2 R_A(a1) e_B + da3 R_A(a1) R_B(a2) e_C, so w = R_A(a1)^T omega
//   = da1 e_A + da2 e_B + da3 R_B(a2) e_C, and (Rodrigues, e_C perpendicular to e_B)
//   R_B(a2) e_C = cos a2 e_C + sin a2 e_B x e_C. Tait-Bryan: e_B x e_C = s e_A with s the parity
//   of (A, B, C), so da3 = w_C / cos a2, da2 = w_B, da1 = w_A - s sin a2 da3. Proper (C = A):
//   e_B x e_A = -s e_L with L the remaining axis and s the parity of (A, B, L), so
//   da3 = -s w_L / sin a2, da2 = w_B, da1 = w_A - cos a2 da3. Static axes R = R_3(a3) R_2(a2) R_1(a1)
//   are rotating axes (3, 2, 1) with the angles, and so the rates, in reverse order.
// The divisor is the singularity sine (|det J|). Within kGimbalLockMargin of det J = 0, damped
// least squares da/dt = (J^T J + l^2 I)^-1 J^T omega, l = kGimbalLockMargin: finite, and the
// gain along the weak direction sigma / (sigma^2 + l^2) is at most 1 / (2 l).
#include "rotrax/control/joint_mapping.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>

namespace rotrax {
namespace {

using std::numbers::pi;
// sin(m) = m - m^3/6 + m^5/120 - ..., the next term is below 1e-22 for m = 1e-3.
constexpr double kSineOfMargin =
    kGimbalLockMargin - kGimbalLockMargin * kGimbalLockMargin * kGimbalLockMargin / 6.0 +
    kGimbalLockMargin * kGimbalLockMargin * kGimbalLockMargin * kGimbalLockMargin * kGimbalLockMargin / 120.0;

// Closed-form rates for rotating axes (ia, ib, ic), first and middle angle by their sines and
// cosines (see the header comment); the singularity sine must be nonzero.
// Without index-addressed temporaries: ib is one of p, q = (ia + 1) mod 3, (ia + 2) mod 3, and the
// axis needed besides ia and ib (C for Tait-Bryan, L for proper) is the other one.
[[gnu::always_inline]] inline Eigen::Vector3d rotating_rates(int ia, int ib, int ic, double s1, double c1, double s2,
                                                             double c2, const Eigen::Vector3d& omega) noexcept {
  // w = R_A(a1)^T omega; (p, q) follow A in cyclic order: R_A(a1)^T e_p = c1 e_p - s1 e_q.
  const int p = ia == 2 ? 0 : ia + 1, q = ia == 0 ? 2 : ia - 1;  // (ia + 1) mod 3, (ia + 2) mod 3
  const double oa = omega[ia], op = omega[p], oq = omega[q];
  const double wp = c1 * op + s1 * oq, wq = c1 * oq - s1 * op;
  const bool forward = ib == p;                                 // parity(ia, ib) = +1
  const double wb = forward ? wp : wq, wo = forward ? wq : wp;  // w[ib], and w at the other axis
  const double parity = forward ? 1.0 : -1.0;
  Eigen::Vector3d r;
  r[1] = wb;
  if (ia != ic) {
    r[2] = wo / c2;
    r[0] = oa - parity * s2 * r[2];
  } else {
    r[2] = -parity * wo / s2;
    r[0] = oa - c2 * r[2];
  }
  return r;
}

// euler_rates with the angles' sines and cosines given (trig.s[n] = sin(angles[n]), ...).
bool rates_from(const Eigen::Vector3d& angles, EulerConvention c, const Eigen::Vector3d& omega, const EulerTrig& trig,
                Eigen::Vector3d& rates) noexcept {
  const double s2 = trig.s[1], c2 = trig.c[1];
  const double sine = c.proper() ? std::abs(s2) : std::abs(c2);
  if (!(sine < kSineOfMargin)) {
    const int a0 = static_cast<int>(c.axes[0]), a1 = static_cast<int>(c.axes[1]), a2 = static_cast<int>(c.axes[2]);
    if (c.frame == AxesFrame::Rotating) {
      rates = rotating_rates(a0, a1, a2, trig.s[0], trig.c[0], s2, c2, omega);
    } else {
      const Eigen::Vector3d r = rotating_rates(a2, a1, a0, trig.s[2], trig.c[2], s2, c2, omega);
      rates = Eigen::Vector3d(r[2], r[1], r[0]);
    }
    return false;
  }
  const Eigen::Matrix3d j = euler_rate_jacobian(angles, c);
  const Eigen::Matrix3d n = j.transpose() * j + kGimbalLockMargin * kGimbalLockMargin * Eigen::Matrix3d::Identity();
  rates = n.ldlt().solve(j.transpose() * omega);
  return true;
}

}  // namespace

double singularity_sine(double a2, EulerConvention c) noexcept {
  return c.proper() ? std::abs(std::sin(a2)) : std::abs(std::cos(a2));
}

double singularity_distance(double a2, EulerConvention c) noexcept {
  return std::asin(std::min(1.0, singularity_sine(a2, c)));
}

bool near_gimbal_lock(double a2, EulerConvention c) noexcept { return singularity_sine(a2, c) < kSineOfMargin; }

bool euler_rates(const Eigen::Vector3d& angles, EulerConvention c, const Eigen::Vector3d& omega,
                 Eigen::Vector3d& rates) noexcept {
  EulerTrig trig;
  for (int n = 0; n < 3; ++n) {
    trig.s[n] = std::sin(angles[n]);
    trig.c[n] = std::cos(angles[n]);
  }
  return rates_from(angles, c, omega, trig, rates);
}

bool euler_rates(const Eigen::Vector3d& angles, const EulerTrig& trig, EulerConvention c, const Eigen::Vector3d& omega,
                 Eigen::Vector3d& rates) noexcept {
  return rates_from(angles, c, omega, trig, rates);
}

JointMapping::JointMapping(const Mount& mount) : mount_(mount), n_(mount.joints.size()) {
  if (n_ != 2 && n_ != 3) throw std::invalid_argument("a mount needs 2 or 3 joints, got " + std::to_string(n_));
  for (std::size_t i = 0; i < n_; ++i) {
    const JointSpec& j = mount.joints[i];
    if (i > 0 && mount.joints[i - 1].axis == j.axis) {
      throw std::invalid_argument("joint '" + j.name + "' turns about the same axis as the joint before it");
    }
    if (j.sign != 1.0 && j.sign != -1.0) throw std::invalid_argument("joint '" + j.name + "': sign must be 1 or -1");
    if (!(j.min < j.max) || std::isnan(j.min) || std::isnan(j.max)) {
      throw std::invalid_argument("joint '" + j.name + "': min must be below max");
    }
    if (!std::isfinite(j.offset) || !std::isfinite(j.max_velocity) || j.max_velocity < 0.0 ||
        !std::isfinite(j.max_acceleration) || j.max_acceleration < 0.0) {
      throw std::invalid_argument("joint '" + j.name +
                                  "': offset, max_velocity and max_acceleration must be finite, the limits >= 0");
    }
  }
  const Axis a = mount.joints[0].axis, b = mount.joints[1].axis;
  chain_ = EulerConvention{{a, b, n_ == 3 ? mount.joints[2].axis : remaining_axis(a, b)}, AxesFrame::Rotating};
}

JointSolution JointMapping::solve(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                  const double* previous) const noexcept {
  EulerTrig trig;
  const EulerAngles principal = to_euler(q, chain_, trig);
  return solve(q, principal, trig, omega, previous);
}

JointSolution JointMapping::solve(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                  const Eigen::Vector3d& omega, const double* previous) const noexcept {
  EulerTrig trig;
  (void)to_euler(q, chain_, trig);  // the sines and cosines of principal's angles, as solve(q, omega, previous)
  return solve(q, principal, trig, omega, previous);
}

JointSolution JointMapping::solve(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                  const EulerTrig& principal_trig, const Eigen::Vector3d& omega,
                                  const double* previous) const noexcept {
  EulerAngles e = principal;
  EulerTrig trig = principal_trig;
  if (previous != nullptr) e = nearest_equivalent(q, principal, principal_trig, chain_, chain_previous(previous), trig);
  Eigen::Vector3d rates;
  const bool damped = rates_from(e.angles, chain_, omega, trig, rates);
  return from_chain(e, trig, rates, damped, previous != nullptr);
}

Eigen::Vector3d JointMapping::chain_previous(const double* previous) const noexcept {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // 2 joints: the dropped angle is nearest to 0
  for (std::size_t i = 0; i < n_; ++i) {
    p[static_cast<Eigen::Index>(i)] = (previous[i] - mount_.joints[i].offset) * mount_.joints[i].sign;
  }
  return p;
}

JointSolution JointMapping::from_chain(const EulerAngles& e, const EulerTrig& trig, const Eigen::Vector3d& rates,
                                       bool damped, bool has_previous) const noexcept {
  const auto& js = mount_.joints;
  const double s2 = trig.s[1], c2 = trig.c[1];
  JointSolution s;
  s.gimbal_lock = damped || e.gimbal_lock;
  s.singularity = chain_.proper() ? std::abs(s2) : std::abs(c2);
  // 2 joints: the dropped angle is principal (in [-pi, pi]) or nearest to 0, so already in [-pi, pi].
  s.residual = n_ == 2 ? std::abs(e.angles[2]) : 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const JointSpec& j = js[i];
    const auto k = static_cast<Eigen::Index>(i);
    double pos = j.sign * e.angles[k] + j.offset;
    if (!has_previous && (pos < j.min || pos > j.max)) {
      // Whole turns into the limits when the principal angle is outside them.
      const double shifted = pos + 2.0 * pi * std::ceil((j.min - pos) / (2.0 * pi));
      if (shifted >= j.min && shifted <= j.max) pos = shifted;
    }
    double vel = j.sign * rates[k];
    if (s.gimbal_lock && j.max_velocity > 0.0) vel = std::clamp(vel, -j.max_velocity, j.max_velocity);
    s.pos[i] = pos;
    s.vel[i] = vel;
  }
  return s;
}

}  // namespace rotrax
