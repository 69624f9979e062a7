// Euler angles in all 24 conventions: 12 axis sequences x static (extrinsic) / rotating
// (intrinsic) axes, in scipy's notation: "xyz" = static axes, R = Rz(a3) Ry(a2) Rx(a1);
// "XYZ" = rotating axes, R = Rx(a1) Ry(a2) Rz(a3). Output ranges as scipy: a1, a3 in [-pi, pi];
// a2 in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper Euler).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

namespace rotrax {

enum class Axis : std::uint8_t { X = 0, Y = 1, Z = 2 };
enum class AxesFrame : std::uint8_t { Static, Rotating };

// Axes as indices x, y, z = 0, 1, 2 (the one copy of each helper: Euler decomposition and rates,
// the mount's joint chain). parity: +1 if e_a x e_b = +e_c for the remaining axis c (a, b in the
// cyclic order x -> y -> z -> x), else -1; so for distinct (a, b, c) the sign of the permutation.
// a != b for both.
[[nodiscard]] constexpr int parity(int a, int b) noexcept {
  return b - a == 1 || b - a == -2 ? 1 : -1;  // (b - a) mod 3 == 1, without a division
}
[[nodiscard]] constexpr int remaining_axis(int a, int b) noexcept { return 3 - a - b; }
[[nodiscard]] constexpr Axis remaining_axis(Axis a, Axis b) noexcept {
  return static_cast<Axis>(remaining_axis(static_cast<int>(a), static_cast<int>(b)));
}

// One of the 24 conventions. Invariant: axes[0] != axes[1] and axes[1] != axes[2].
struct EulerConvention {
  std::array<Axis, 3> axes{Axis::Z, Axis::Y, Axis::X};
  AxesFrame frame = AxesFrame::Rotating;

  [[nodiscard]] constexpr bool proper() const noexcept { return axes[0] == axes[2]; }
  [[nodiscard]] constexpr bool tait_bryan() const noexcept { return !proper(); }
  // "xyz" (static) or "XYZ" (rotating).
  [[nodiscard]] std::string name() const;
  // Accepts "xyz" / "XYZ", and the spelled-out forms "xyz static", "XYZ rotating",
  // "static xyz", "rotating-xyz", "extrinsic xyz", "intrinsic XYZ" (case of the sequence then
  // does not matter). nullopt for anything else.
  [[nodiscard]] static std::optional<EulerConvention> parse(std::string_view text);
  // All 24, in a fixed order (12 sequences static, then the same 12 rotating).
  [[nodiscard]] static const std::array<EulerConvention, 24>& all() noexcept;

  friend constexpr bool operator==(const EulerConvention&, const EulerConvention&) = default;

  // The 24 by name, in scipy's notation: upper case rotating axes (intrinsic), lower case static
  // axes (extrinsic). EulerConvention::ZYX is the default, the usual pan-tilt chain.
  static const EulerConvention XYZ, XZY, YXZ, YZX, ZXY, ZYX, XYX, XZX, YXY, YZY, ZXZ, ZYZ;
  static const EulerConvention xyz, xzy, yxz, yzx, zxy, zyx, xyx, xzx, yxy, yzy, zxz, zyz;
};

inline constexpr EulerConvention EulerConvention::XYZ{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::XZY{{Axis::X, Axis::Z, Axis::Y}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::YXZ{{Axis::Y, Axis::X, Axis::Z}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::YZX{{Axis::Y, Axis::Z, Axis::X}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::ZXY{{Axis::Z, Axis::X, Axis::Y}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::ZYX{{Axis::Z, Axis::Y, Axis::X}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::XYX{{Axis::X, Axis::Y, Axis::X}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::XZX{{Axis::X, Axis::Z, Axis::X}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::YXY{{Axis::Y, Axis::X, Axis::Y}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::YZY{{Axis::Y, Axis::Z, Axis::Y}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::ZXZ{{Axis::Z, Axis::X, Axis::Z}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::ZYZ{{Axis::Z, Axis::Y, Axis::Z}, AxesFrame::Rotating};
inline constexpr EulerConvention EulerConvention::xyz{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::xzy{{Axis::X, Axis::Z, Axis::Y}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::yxz{{Axis::Y, Axis::X, Axis::Z}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::yzx{{Axis::Y, Axis::Z, Axis::X}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::zxy{{Axis::Z, Axis::X, Axis::Y}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::zyx{{Axis::Z, Axis::Y, Axis::X}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::xyx{{Axis::X, Axis::Y, Axis::X}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::xzx{{Axis::X, Axis::Z, Axis::X}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::yxy{{Axis::Y, Axis::X, Axis::Y}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::yzy{{Axis::Y, Axis::Z, Axis::Y}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::zxz{{Axis::Z, Axis::X, Axis::Z}, AxesFrame::Static};
inline constexpr EulerConvention EulerConvention::zyz{{Axis::Z, Axis::Y, Axis::Z}, AxesFrame::Static};

struct EulerAngles {
  Eigen::Vector3d angles = Eigen::Vector3d::Zero();  // [rad] (a1, a2, a3)
  // a2 within 1e-7 rad of its singular value (scipy's threshold): a3 = 0 and a1 carries the
  // whole rotation (the rebuilt matrix is then exact to ~1e-7).
  bool gimbal_lock = false;
};

[[nodiscard]] Eigen::Quaterniond from_euler(const Eigen::Vector3d& angles, EulerConvention c) noexcept;
[[nodiscard]] Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, EulerConvention c) noexcept;

// Decomposition in scipy's output ranges. Never NaN. At gimbal lock the flag is set.
[[nodiscard]] EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c) noexcept;
// The equivalent triple nearest to `previous` (each angle may leave its principal range, so a
// stream of setpoints has no 2 pi jumps). At gimbal lock, a1 and a3 share the free angle so as
// to stay nearest to `previous`.
[[nodiscard]] EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c,
                                   const Eigen::Vector3d& previous) noexcept;

// The same triple as to_euler(q, c, previous), bit for bit, given principal = to_euler(q, c), the
// decomposition already made: q is decomposed again only at gimbal lock.
[[nodiscard]] EulerAngles nearest_equivalent(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                             EulerConvention c, const Eigen::Vector3d& previous) noexcept;

// Sines and cosines of the three angles of a triple, in its order.
struct EulerTrig {
  std::array<double, 3> s{}, c{};
};
// to_euler(q, c) (the same angles, bit for bit) and the sines and cosines of its angles, from the
// decomposition's own terms (no sin or cos call; at gimbal lock std::sin and std::cos of the
// angles): they agree with std::sin and std::cos of the angles to ~1e-15 (tests/math/euler_trig_test.cpp).
[[nodiscard]] EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c, EulerTrig& trig) noexcept;
// nearest_equivalent(q, principal, c, previous) (bit for bit), and the sines and cosines of its
// angles from principal_trig (those of principal) by the exact sign changes between equivalent
// triples.
[[nodiscard]] EulerAngles nearest_equivalent(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                             const EulerTrig& principal_trig, EulerConvention c,
                                             const Eigen::Vector3d& previous, EulerTrig& trig) noexcept;

// nearest_equivalent(q, principal, principal_trig, c, previous, trig) for two previous triples at
// once (e.g. a setpoint's Euler stream and a mount's joints in the same convention): the same
// results bit for bit, the decomposition shared. `second`: the result is the rotation's second triple, (a1 + pi, pi - a2,
// a3 + pi) for Tait-Bryan or (a1 + pi, -a2, a3 + pi) for proper Euler up to whole turns, whose
// rates are those of the first with the middle one negated (false at gimbal lock).
struct NearestTriple {
  EulerAngles angles;
  EulerTrig trig;
  bool second = false;
};
void nearest_equivalents(const Eigen::Quaterniond& q, const EulerAngles& principal, const EulerTrig& principal_trig,
                         EulerConvention c, const Eigen::Vector3d& previous_a, const Eigen::Vector3d& previous_b,
                         NearestTriple& a, NearestTriple& b) noexcept;
// The same with the decomposition to_euler(q, c, trig) done inside (one call, its results kept in
// registers: the setpoint's hot path): the same results bit for bit.
void nearest_equivalents(const Eigen::Quaterniond& q, EulerConvention c, const Eigen::Vector3d& previous_a,
                         const Eigen::Vector3d& previous_b, NearestTriple& a, NearestTriple& b) noexcept;

// World-frame angular velocity from Euler rates: omega = J(angles) * d(angles)/dt.
// det J = 0 exactly at gimbal lock.
[[nodiscard]] Eigen::Matrix3d euler_rate_jacobian(const Eigen::Vector3d& angles, EulerConvention c) noexcept;

}  // namespace rotrax
