// Orientation -> joint angles for a mount: the axis chain is an intrinsic (rotating-axes) Euler
// decomposition R = R_A(j1) R_B(j2) [R_C(j3)]; a 2-axis chain uses the Tait-Bryan sequence
// completed by the remaining axis and drops the third angle. Joint rates from omega through the
// inverse of the Euler-rate Jacobian (damped near gimbal lock, so never NaN or infinite).
#pragma once

#include <array>
#include <cstddef>

#include <Eigen/Geometry>

#include "rotrax/control/mount.hpp"
#include "rotrax/math/euler.hpp"

namespace rotrax {

// Below this distance of the middle angle from its singular value [rad] rates are damped and the
// sample is flagged as gimbal lock.
inline constexpr double kGimbalLockMargin = 1e-3;

// Distance [rad] of the middle Euler angle a2 from the convention's singular values
// (Tait-Bryan: +-pi/2; proper: 0, pi), in [0, pi/2], and its sine (|cos a2| or |sin a2|, no asin).
[[nodiscard]] double singularity_distance(double a2, EulerConvention c) noexcept;
[[nodiscard]] double singularity_sine(double a2, EulerConvention c) noexcept;
// singularity_distance(a2, c) < kGimbalLockMargin, without the asin.
[[nodiscard]] bool near_gimbal_lock(double a2, EulerConvention c) noexcept;

// Euler rates from a world-frame omega: solves J(angles) rates = omega (in closed form), damped
// least squares within kGimbalLockMargin of a singularity. Returns true when damped.
bool euler_rates(const Eigen::Vector3d& angles, EulerConvention c, const Eigen::Vector3d& omega,
                 Eigen::Vector3d& rates) noexcept;
// The same with the angles' sines and cosines given (e.g. from to_euler(q, c, trig)): no sin or cos.
bool euler_rates(const Eigen::Vector3d& angles, const EulerTrig& trig, EulerConvention c, const Eigen::Vector3d& omega,
                 Eigen::Vector3d& rates) noexcept;

struct JointSolution {
  std::array<double, 3> pos{};  // [rad] joint space (sign and offset applied)
  std::array<double, 3> vel{};  // [rad/s]
  bool gimbal_lock = false;     // rates damped (and clamped to max_velocity) near a singularity
  double singularity = 0.0;     // singularity_sine of the chain's middle angle (asin: [rad])
  double residual = 0.0;        // 2-axis: the dropped rotation about the third axis [rad]
};

class JointMapping {
 public:
  // Throws std::invalid_argument unless 2 or 3 joints, consecutive axes differ, sign is +-1,
  // min < max, max_velocity >= 0, max_acceleration >= 0, all finite.
  explicit JointMapping(const Mount& mount);

  [[nodiscard]] std::size_t size() const noexcept { return n_; }
  [[nodiscard]] const Mount& mount() const noexcept { return mount_; }
  // The chain as a rotating-axes convention (for 2 joints the third axis completes it).
  [[nodiscard]] EulerConvention chain() const noexcept { return chain_; }

  // Joints for orientation q and world-frame omega [rad/s]. `previous` (joint space, size() values,
  // may be null): the solution nearest to it (multi-turn continuity); without it, principal
  // angles shifted by whole turns into the joint limits where possible. noexcept, no allocation.
  [[nodiscard]] JointSolution solve(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                                    const double* previous) const noexcept;
  // The same with principal = to_euler(q, chain()) already computed (bit for bit the same result;
  // it decomposes q again for the angles' sines and cosines, which the overload below is given).
  [[nodiscard]] JointSolution solve(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                    const Eigen::Vector3d& omega, const double* previous) const noexcept;
  // The same with principal = to_euler(q, chain(), principal_trig): no trigonometric call either.
  [[nodiscard]] JointSolution solve(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                    const EulerTrig& principal_trig, const Eigen::Vector3d& omega,
                                    const double* previous) const noexcept;

  // The parts of solve() after the decomposition, for a caller that shares one decomposition (and
  // its nearest equivalents and rates) between an Euler stream and the joints (to_setpoint):
  // `previous` joint positions (size() values) as chain angles, (pos - offset) * sign, the dropped
  // third 0; and the solution from the chain angles e nearest to them (or principal without a
  // previous), their sines and cosines, rates and whether the rates were damped.
  [[nodiscard]] Eigen::Vector3d chain_previous(const double* previous) const noexcept;
  [[nodiscard]] JointSolution from_chain(const EulerAngles& e, const EulerTrig& trig, const Eigen::Vector3d& rates,
                                         bool damped, bool has_previous) const noexcept;

 private:
  Mount mount_;
  EulerConvention chain_;
  std::size_t n_ = 0;
};

}  // namespace rotrax
