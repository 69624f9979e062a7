// Euler angles in the 24 conventions. Decomposition: the direct quaternion method of Bernardes &
// Viollet 2022, "Quaternion to Euler angles conversion: a direct, general and computationally
// efficient method", PLoS ONE 17(11), derived below for static axes; rotating axes by reversal.
// Invariant: outputs are finite for every input; first and third angles in [-pi, pi].
#include "rotrax/math/euler.hpp"

#include <cctype>
#include <cmath>
#include <numbers>

#include "euler_nearest.hpp"
#include "rotrax/math/pair.hpp"
#include "rotrax/math/trig_kernels.hpp"

namespace rotrax {

namespace {

using std::numbers::pi;
// Distance [rad] of the middle angle from its singular value below which the decomposition
// reports gimbal lock (scipy's threshold). Closer than this the split between a1 and a3 is not
// determined by q to better than ~1e-9 rad anyway.
constexpr double lock_tolerance = 1e-7;

int index(Axis a) noexcept { return static_cast<int>(a); }

Eigen::Quaterniond elemental_quaternion(Axis a, double t) noexcept {
  Eigen::Quaterniond q(std::cos(0.5 * t), 0.0, 0.0, 0.0);
  q.vec()[index(a)] = std::sin(0.5 * t);
  return q;
}

Eigen::Matrix3d elemental_matrix(Axis a, double t) noexcept {
  return Eigen::AngleAxisd(t, Eigen::Vector3d::Unit(index(a))).toRotationMatrix();
}

// Wraps an angle in [-2 pi, 2 pi] to [-pi, pi].
double wrap(double x) noexcept {
  if (x < -pi) {
    return x + 2.0 * pi;
  }
  if (x > pi) {
    return x - 2.0 * pi;
  }
  return x;
}

enum class Lock { None, Zero, Pi };  // proper-form middle angle away from, at 0, at pi

struct Decomposition {
  Eigen::Vector3d angles;
  Lock lock = Lock::None;
  // At lock a1 + lock_sign * a3 is what the rotation determines (mod 2 pi).
  double lock_sign = 1.0;
  EulerTrig trig;  // sines and cosines of `angles` (at lock from std::sin and std::cos)
};

EulerTrig trig_of(const Eigen::Vector3d& a) noexcept {
  EulerTrig t;
  for (int n = 0; n < 3; ++n) {
    t.s[n] = std::sin(a[n]);
    t.c[n] = std::cos(a[n]);
  }
  return t;
}

[[gnu::always_inline]] inline Decomposition decompose(const Eigen::Quaterniond& q, EulerConvention c) noexcept {
  // Static-axes view: R = R_k(e3) R_j(e2) R_i(e1). Rotating axes A, B, C with angles (a1, a2, a3)
  // give R = R_A(a1) R_B(a2) R_C(a3), i.e. static axes (C, B, A) with angles (a3, a2, a1).
  const bool rotating = c.frame == AxesFrame::Rotating;
  const int i = index(rotating ? c.axes[2] : c.axes[0]);
  const int j = index(c.axes[1]);
  const int k = index(rotating ? c.axes[0] : c.axes[2]);
  const bool proper = i == k;
  const int l = proper ? remaining_axis(i, j) : k;  // the axis that is neither i nor j
  const double eps = parity(i, j);                  // e_i e_j = eps e_l (quaternion product)
  const double w = q.w();
  const Eigen::Vector3d v = q.vec();
  // Proper sequences (i, j, i), with h2 = e2/2, sigma = (e1 + e3)/2, delta = (e3 - e1)/2:
  //   q = q_i(e3) q_j(e2) q_i(e1) = cos h2 (cos sigma + sin sigma e_i) + sin h2 (cos delta e_j
  //       + eps sin delta e_l),
  //   so (a, b, c, d) = (w, x_i, x_j, eps x_l) = (cos h2 cos sigma, cos h2 sin sigma,
  //   sin h2 cos delta, sin h2 sin delta): e2 = 2 atan2(|(c, d)|, |(a, b)|) in [0, pi] (both
  //   norms are >= 0, so no acos and no loss near 0 or pi), sigma = atan2(b, a),
  //   delta = atan2(d, c), e1 = sigma - delta, e3 = sigma + delta. -q shifts sigma and delta by
  //   pi: e1 is unchanged and e3 moves by 2 pi, which the final wrap removes.
  // Tait-Bryan (i, j, k): R_j(pi/2) maps e_k to eps e_i, so R_j(pi/2) R = R_i(eps e3)
  //   R_j(e2 + pi/2) R_i(e1), a proper sequence (i, j, i) with middle angle e2 + pi/2 in [0, pi].
  //   Its quaternion is (1 + e_j) q / sqrt2 = (w - x_j, x_i + eps x_k, x_j + w, x_k - eps x_i) in
  //   (w, i, j, k) order (sqrt2 cancels in every atan2); then e2 = theta - pi/2, e3 = eps * third.
  double a = w;
  double b = v[i];
  double cc = v[j];
  double d = eps * v[l];
  if (!proper) {
    a = w - v[j];
    b = v[i] + eps * v[k];
    cc = v[j] + w;
    d = eps * v[k] - v[i];
  }
  const double n1sq = a * a + b * b, n2sq = cc * cc + d * d;
  // The two norms, half_sum = atan2(b, a) and half_diff = atan2(d, cc) = (e3 - e1) / 2 two at a
  // time in the two lanes of a pair (the same bits as one at a time).
  const simd::Pair n = simd::sqrt(simd::pair(n1sq, n2sq));
  const double n1 = n[0], n2 = n[1];
  double theta = 2.0 * kernel::atan2_nonnegative(n2, n1);  // [0, pi] (n1, n2 >= +0: square roots of sums of squares)
  const simd::Pair halves = kernel::atan2(simd::pair(b, d), simd::pair(a, cc));
  const double half_sum = halves[0], half_diff = halves[1];
  Decomposition out;
  out.lock = theta <= lock_tolerance ? Lock::Zero : (theta >= pi - lock_tolerance ? Lock::Pi : Lock::None);
  double e1 = 0.0;
  double e3 = 0.0;
  // Sines and cosines from the same terms: (a, b) / n1 and (cc, d) / n2 are the cosine and sine of
  // half_sum and half_diff, so by the addition theorems cos e1 = (a cc + b d) / (n1 n2),
  // sin e1 = (b cc - a d) / (n1 n2), cos e3 = (a cc - b d) / (n1 n2), sin e3 = (b cc + a d) / (n1 n2);
  // and with theta/2 = atan2(n2, n1), sin theta = 2 n1 n2 / (n1^2 + n2^2),
  // cos theta = (n1^2 - n2^2) / (n1^2 + n2^2). Away from lock n1, n2 > 0 (no 0/0).
  double s1 = 0.0, c1 = 1.0, s3 = 0.0, c3 = 1.0, st = 0.0, ct = 1.0;
  if (out.lock == Lock::None) {
    e1 = half_sum - half_diff;
    e3 = half_sum + half_diff;
    const simd::Pair inverses = 1.0 / simd::pair(n1 * n2, n1sq + n2sq);
    const double r = inverses[0], rn = inverses[1];
    c1 = (a * cc + b * d) * r, s1 = (b * cc - a * d) * r;
    c3 = (a * cc - b * d) * r, s3 = (b * cc + a * d) * r;
    st = 2.0 * n1 * n2 * rn, ct = (n1sq - n2sq) * rn;
  } else {
    // At theta = 0 only e1 + e3 = 2 s is determined, at theta = pi only e3 - e1 = 2 half_diff.
    // The angle that ends up third in the caller's order is set to 0 (e3 for static axes, e1 for
    // rotating ones, which are reversed below).
    const bool at_zero = out.lock == Lock::Zero;
    if (rotating) {
      e3 = at_zero ? 2.0 * half_sum : 2.0 * half_diff;
    } else {
      e1 = at_zero ? 2.0 * half_sum : -2.0 * half_diff;
    }
    // Invariant combination in the static view: e1 + e3 (theta = 0) or e1 - e3 (theta = pi);
    // a3 = eps e3 for Tait-Bryan; the reversal swaps a1, a3 and keeps the sign.
    out.lock_sign = (at_zero ? 1.0 : -1.0) * (proper ? 1.0 : eps);
  }
  double s2 = st, c2 = ct;
  if (!proper) {
    e3 *= eps;
    s3 *= eps;
    theta -= 0.5 * pi;
    s2 = -ct, c2 = st;  // sin, cos (theta - pi/2)
  }
  out.angles = rotating ? Eigen::Vector3d(wrap(e3), theta, wrap(e1)) : Eigen::Vector3d(wrap(e1), theta, wrap(e3));
  if (out.lock == Lock::None) {
    out.trig = rotating ? EulerTrig{{s3, s2, s1}, {c3, c2, c1}} : EulerTrig{{s1, s2, s3}, {c1, c2, c3}};
  } else {
    out.trig = trig_of(out.angles);
  }
  return out;
}

constexpr std::array<std::array<Axis, 3>, 12> sequences{{
    {Axis::X, Axis::Y, Axis::X},
    {Axis::X, Axis::Y, Axis::Z},
    {Axis::X, Axis::Z, Axis::X},
    {Axis::X, Axis::Z, Axis::Y},
    {Axis::Y, Axis::X, Axis::Y},
    {Axis::Y, Axis::X, Axis::Z},
    {Axis::Y, Axis::Z, Axis::X},
    {Axis::Y, Axis::Z, Axis::Y},
    {Axis::Z, Axis::X, Axis::Y},
    {Axis::Z, Axis::X, Axis::Z},
    {Axis::Z, Axis::Y, Axis::X},
    {Axis::Z, Axis::Y, Axis::Z},
}};

// "xyz" in either case -> axes; nullopt unless a valid sequence.
std::optional<std::array<Axis, 3>> parse_sequence(std::string_view s) noexcept {
  if (s.size() != 3) {
    return std::nullopt;
  }
  std::array<Axis, 3> axes{};
  for (std::size_t n = 0; n < 3; ++n) {
    const char ch = static_cast<char>(std::tolower(static_cast<unsigned char>(s[n])));
    if (ch < 'x' || ch > 'z') {
      return std::nullopt;
    }
    axes[n] = static_cast<Axis>(ch - 'x');
  }
  if (axes[0] == axes[1] || axes[1] == axes[2]) {
    return std::nullopt;
  }
  return axes;
}

bool iequals(std::string_view a, std::string_view b) noexcept {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t n = 0; n < a.size(); ++n) {
    if (std::tolower(static_cast<unsigned char>(a[n])) != std::tolower(static_cast<unsigned char>(b[n]))) {
      return false;
    }
  }
  return true;
}

std::optional<AxesFrame> parse_frame(std::string_view s) noexcept {
  if (iequals(s, "static") || iequals(s, "extrinsic")) {
    return AxesFrame::Static;
  }
  if (iequals(s, "rotating") || iequals(s, "intrinsic")) {
    return AxesFrame::Rotating;
  }
  return std::nullopt;
}

}  // namespace

std::string EulerConvention::name() const {
  std::string out(3, 'x');
  for (std::size_t n = 0; n < 3; ++n) {
    out[n] = static_cast<char>((frame == AxesFrame::Static ? 'x' : 'X') + index(axes[n]));
  }
  return out;
}

std::optional<EulerConvention> EulerConvention::parse(std::string_view text) {
  const auto trim = [](std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front())) != 0) {
      s.remove_prefix(1);
    }
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) {
      s.remove_suffix(1);
    }
    return s;
  };
  text = trim(text);
  if (text.size() == 3) {
    // Short form: the case says the frame, so it must be uniform.
    const auto axes = parse_sequence(text);
    const bool lower = text.find_first_of("XYZ") == std::string_view::npos;
    const bool upper = text.find_first_of("xyz") == std::string_view::npos;
    if (!axes || lower == upper) {
      return std::nullopt;
    }
    return EulerConvention{*axes, lower ? AxesFrame::Static : AxesFrame::Rotating};
  }
  // Spelled-out form: a sequence and a frame word, in either order, separated by white space,
  // '-' or '_'.
  const std::size_t sep = text.find_first_of(" \t-_");
  if (sep == std::string_view::npos) {
    return std::nullopt;
  }
  const std::string_view first = text.substr(0, sep);
  std::string_view second = text.substr(sep + 1);
  while (!second.empty() && (second.front() == '-' || second.front() == '_' ||
                             std::isspace(static_cast<unsigned char>(second.front())) != 0)) {
    second.remove_prefix(1);
  }
  auto axes = parse_sequence(first);
  auto frame = parse_frame(second);
  if (!axes || !frame) {
    axes = parse_sequence(second);
    frame = parse_frame(first);
  }
  if (!axes || !frame) {
    return std::nullopt;
  }
  return EulerConvention{*axes, *frame};
}

const std::array<EulerConvention, 24>& EulerConvention::all() noexcept {
  static const std::array<EulerConvention, 24> conventions = [] {
    std::array<EulerConvention, 24> out{};
    for (std::size_t n = 0; n < 12; ++n) {
      out[n] = EulerConvention{sequences[n], AxesFrame::Static};
      out[n + 12] = EulerConvention{sequences[n], AxesFrame::Rotating};
    }
    return out;
  }();
  return conventions;
}

Eigen::Quaterniond from_euler(const Eigen::Vector3d& angles, EulerConvention c) noexcept {
  const Eigen::Quaterniond q1 = elemental_quaternion(c.axes[0], angles[0]);
  const Eigen::Quaterniond q2 = elemental_quaternion(c.axes[1], angles[1]);
  const Eigen::Quaterniond q3 = elemental_quaternion(c.axes[2], angles[2]);
  return c.frame == AxesFrame::Static ? q3 * q2 * q1 : q1 * q2 * q3;
}

Eigen::Matrix3d euler_to_matrix(const Eigen::Vector3d& angles, EulerConvention c) noexcept {
  const Eigen::Matrix3d r1 = elemental_matrix(c.axes[0], angles[0]);
  const Eigen::Matrix3d r2 = elemental_matrix(c.axes[1], angles[1]);
  const Eigen::Matrix3d r3 = elemental_matrix(c.axes[2], angles[2]);
  return c.frame == AxesFrame::Static ? Eigen::Matrix3d(r3 * r2 * r1) : Eigen::Matrix3d(r1 * r2 * r3);
}

EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c) noexcept {
  const Decomposition d = decompose(q, c);
  return EulerAngles{d.angles, d.lock != Lock::None};
}

EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c, EulerTrig& trig) noexcept {
  const Decomposition d = decompose(q, c);
  trig = d.trig;
  return EulerAngles{d.angles, d.lock != Lock::None};
}

namespace {

EulerAngles nearest_regular(const Eigen::Vector3d& a, EulerConvention c, const Eigen::Vector3d& p,
                            bool& second) noexcept {
  return euler_detail::choose(euler_detail::candidates(a, c, p), p, second);
}

}  // namespace

EulerAngles nearest_equivalent(const Eigen::Quaterniond& q, const EulerAngles& principal, EulerConvention c,
                               const Eigen::Vector3d& previous) noexcept {
  if (principal.gimbal_lock) return to_euler(q, c, previous);
  bool second = false;
  return nearest_regular(principal.angles, c, previous, second);
}

EulerAngles nearest_equivalent(const Eigen::Quaterniond& q, const EulerAngles& principal,
                               const EulerTrig& principal_trig, EulerConvention c, const Eigen::Vector3d& previous,
                               EulerTrig& trig) noexcept {
  if (principal.gimbal_lock) {
    const EulerAngles e = to_euler(q, c, previous);
    trig = trig_of(e.angles);
    return e;
  }
  bool second = false;
  const EulerAngles e = nearest_regular(principal.angles, c, previous, second);
  trig = euler_detail::chosen_trig(principal_trig, c, second);
  return e;
}

namespace {

[[gnu::always_inline]] inline void nearest_two(const Eigen::Quaterniond& q, const EulerAngles& principal,
                                               const EulerTrig& principal_trig, EulerConvention c,
                                               const Eigen::Vector3d& previous_a, const Eigen::Vector3d& previous_b,
                                               NearestTriple& a, NearestTriple& b) noexcept {
  if (principal.gimbal_lock) {
    a.angles = nearest_equivalent(q, principal, principal_trig, c, previous_a, a.trig);
    b.angles = nearest_equivalent(q, principal, principal_trig, c, previous_b, b.trig);
    a.second = b.second = false;
    return;
  }
  if (euler_detail::nearest_first(principal.angles, previous_a, previous_b, a.angles.angles, b.angles.angles)) {
    a.angles.gimbal_lock = b.angles.gimbal_lock = false;
    a.second = b.second = false;
    a.trig = b.trig = principal_trig;
    return;
  }
  a.angles = euler_detail::choose(euler_detail::candidates(principal.angles, c, previous_a), previous_a, a.second);
  b.angles = euler_detail::choose(euler_detail::candidates(principal.angles, c, previous_b), previous_b, b.second);
  a.trig = euler_detail::chosen_trig(principal_trig, c, a.second);
  b.trig = euler_detail::chosen_trig(principal_trig, c, b.second);
}

}  // namespace

void nearest_equivalents(const Eigen::Quaterniond& q, const EulerAngles& principal, const EulerTrig& principal_trig,
                         EulerConvention c, const Eigen::Vector3d& previous_a, const Eigen::Vector3d& previous_b,
                         NearestTriple& a, NearestTriple& b) noexcept {
  nearest_two(q, principal, principal_trig, c, previous_a, previous_b, a, b);
}

void nearest_equivalents(const Eigen::Quaterniond& q, EulerConvention c, const Eigen::Vector3d& previous_a,
                         const Eigen::Vector3d& previous_b, NearestTriple& a, NearestTriple& b) noexcept {
  const Decomposition d = decompose(q, c);
  nearest_two(q, EulerAngles{d.angles, d.lock != Lock::None}, d.trig, c, previous_a, previous_b, a, b);
}

EulerAngles to_euler(const Eigen::Quaterniond& q, EulerConvention c, const Eigen::Vector3d& previous) noexcept {
  const Decomposition d = decompose(q, c);
  const Eigen::Vector3d& p = previous;
  if (d.lock == Lock::None) {
    bool second = false;
    return nearest_regular(d.angles, c, p, second);
  }
  // Lock: only K = a1 + s a3 (mod 2 pi) is fixed. Over the family (K' - s t, t), K' = K + 2 pi n,
  // the distance to p is minimal at t = p3 + s (K' - p1 - s p3) / 2 (both residuals are then
  // (K' - p1 - s p3) / 2), so K' is taken nearest to p1 + s p3.
  const double s = d.lock_sign;
  using euler_detail::nearest;
  const double k = nearest(d.angles[0] + s * d.angles[2], p[0] + s * p[2]);
  const double t = p[2] + s * (k - p[0] - s * p[2]) / 2.0;
  return EulerAngles{Eigen::Vector3d(k - s * t, nearest(d.angles[1], p[1]), t), true};
}

Eigen::Matrix3d euler_rate_jacobian(const Eigen::Vector3d& angles, EulerConvention c) noexcept {
  // Differentiating R gives dR R^T = [omega]x with, for static axes R = R_3(a3) R_2(a2) R_1(a1),
  //   omega = da1 R_3(a3) R_2(a2) e_1 + da2 R_3(a3) e_2 + da3 e_3,
  // and for rotating axes R = R_1(a1) R_2(a2) R_3(a3),
  //   omega = da1 e_1 + da2 R_1(a1) e_2 + da3 R_1(a1) R_2(a2) e_3   (world frame, [rad/s]).
  const Eigen::Vector3d e1 = Eigen::Vector3d::Unit(index(c.axes[0]));
  const Eigen::Vector3d e2 = Eigen::Vector3d::Unit(index(c.axes[1]));
  const Eigen::Vector3d e3 = Eigen::Vector3d::Unit(index(c.axes[2]));
  Eigen::Matrix3d j;
  if (c.frame == AxesFrame::Static) {
    const Eigen::Matrix3d r3 = elemental_matrix(c.axes[2], angles[2]);
    j.col(2) = e3;
    j.col(1) = r3 * e2;
    j.col(0) = r3 * (elemental_matrix(c.axes[1], angles[1]) * e1);
  } else {
    const Eigen::Matrix3d r1 = elemental_matrix(c.axes[0], angles[0]);
    j.col(0) = e1;
    j.col(1) = r1 * e2;
    j.col(2) = r1 * (elemental_matrix(c.axes[1], angles[1]) * e3);
  }
  return j;
}

}  // namespace rotrax
