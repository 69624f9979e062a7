// Mount chain decomposition and joint rates (see joint_mapping.hpp).
// Rates: omega = J(a) da/dt (euler_rate_jacobian), so da/dt = J^-1 omega; det J vanishes with the
// sine (proper) or cosine (Tait-Bryan) of the middle angle. Within kGimbalLockMargin of that,
// damped least squares da/dt = (J^T J + l^2 I)^-1 J^T omega, l = kGimbalLockMargin: finite, and the
// gain along the weak direction sigma / (sigma^2 + l^2) is at most 1 / (2 l).
#include "rotrax/control/joint_mapping.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Cholesky>
#include <Eigen/LU>

namespace rotrax {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double wrap_pi(double x) noexcept { return std::remainder(x, kTwoPi); }

Axis remaining_axis(Axis a, Axis b) noexcept {
  return static_cast<Axis>(3 - static_cast<int>(a) - static_cast<int>(b));
}

}  // namespace

double singularity_sine(double a2, EulerConvention c) noexcept {
  return c.proper() ? std::abs(std::sin(a2)) : std::abs(std::cos(a2));
}

double singularity_distance(double a2, EulerConvention c) noexcept {
  return std::asin(std::min(1.0, singularity_sine(a2, c)));
}

bool near_gimbal_lock(double a2, EulerConvention c) noexcept {
  // sin(m) = m - m^3/6 + m^5/120 - ..., the next term is below 1e-22 for m = 1e-3.
  constexpr double m = kGimbalLockMargin;
  constexpr double sine_of_margin = m - m * m * m / 6.0 + m * m * m * m * m / 120.0;
  return singularity_sine(a2, c) < sine_of_margin;
}

bool euler_rates(const Eigen::Vector3d& angles, EulerConvention c, const Eigen::Vector3d& omega,
                 Eigen::Vector3d& rates) noexcept {
  const Eigen::Matrix3d j = euler_rate_jacobian(angles, c);
  if (!near_gimbal_lock(angles[1], c)) {
    rates = j.inverse() * omega;  // |det J| = singularity sine >= sin(margin): well conditioned
    return false;
  }
  const Eigen::Matrix3d n = j.transpose() * j + kGimbalLockMargin * kGimbalLockMargin * Eigen::Matrix3d::Identity();
  rates = n.ldlt().solve(j.transpose() * omega);
  return true;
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
    if (!std::isfinite(j.offset) || !std::isfinite(j.max_velocity) || j.max_velocity < 0.0) {
      throw std::invalid_argument("joint '" + j.name + "': offset and max_velocity must be finite, max_velocity >= 0");
    }
  }
  const Axis a = mount.joints[0].axis, b = mount.joints[1].axis;
  chain_ = EulerConvention{{a, b, n_ == 3 ? mount.joints[2].axis : remaining_axis(a, b)}, AxesFrame::Rotating};
}

JointSolution JointMapping::solve(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                  const double* previous) const noexcept {
  const auto& js = mount_.joints;
  EulerAngles e;
  if (previous != nullptr) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();  // 2 joints: the dropped angle is nearest to 0
    for (std::size_t i = 0; i < n_; ++i) p[static_cast<Eigen::Index>(i)] = (previous[i] - js[i].offset) * js[i].sign;
    e = to_euler(q, chain_, p);
  } else {
    e = to_euler(q, chain_);
  }
  Eigen::Vector3d rates;
  const bool damped = euler_rates(e.angles, chain_, omega, rates);

  JointSolution s;
  s.gimbal_lock = damped || e.gimbal_lock;
  s.singularity = singularity_sine(e.angles[1], chain_);
  s.residual = n_ == 2 ? std::abs(wrap_pi(e.angles[2])) : 0.0;
  for (std::size_t i = 0; i < n_; ++i) {
    const JointSpec& j = js[i];
    const auto k = static_cast<Eigen::Index>(i);
    double pos = j.sign * e.angles[k] + j.offset;
    if (previous == nullptr && (pos < j.min || pos > j.max)) {
      // Whole turns into the limits when the principal angle is outside them.
      const double shifted = pos + kTwoPi * std::ceil((j.min - pos) / kTwoPi);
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
