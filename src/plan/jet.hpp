// Second-order forward-mode dual numbers ("jets": value, first and second derivative in one
// variable) and the quaternion operations the spline needs, evaluated on them. Private to src/plan.
// Invariant of a Jet x: x.d = dx/du, x.dd = d2x/du2 of the same function x(u).
#pragma once

namespace rotrax::plan_detail {

struct Jet {
  double v = 0.0, d = 0.0, dd = 0.0;
};

inline Jet operator+(Jet a, Jet b) noexcept { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
inline Jet operator-(Jet a, Jet b) noexcept { return {a.v - b.v, a.d - b.d, a.dd - b.dd}; }
// Leibniz: (ab)'' = a'' b + 2 a' b' + a b''.
inline Jet operator*(Jet a, Jet b) noexcept {
  return {a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
inline Jet operator*(double k, Jet a) noexcept { return {k * a.v, k * a.d, k * a.dd}; }
// q = a / b with r = 1 / b.v given: q' = (a' - q b') r, q'' = (a'' - 2 q' b' - q b'') r.
inline Jet quotient(Jet a, Jet b, double r) noexcept {
  const double q = a.v * r;
  const double q1 = (a.d - q * b.d) * r;
  return {q, q1, (a.dd - 2.0 * q1 * b.d - q * b.dd) * r};
}
// f(x(u)) from f(x), f'(x), f''(x): chain rule to second order.
inline Jet chain(double f, double f1, double f2, Jet x) noexcept { return {f, f1 * x.d, f2 * x.d * x.d + f1 * x.dd}; }

// Hamilton quaternion with plain components (w, x, y, z).
struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

inline Quat operator*(const Quat& a, const Quat& b) noexcept {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
inline Quat operator+(const Quat& a, const Quat& b) noexcept { return {a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Quat operator*(double k, const Quat& a) noexcept { return {k * a.w, k * a.x, k * a.y, k * a.z}; }
inline double dot(const Quat& a, const Quat& b) noexcept { return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z; }

// A quaternion-valued function of u with its first two derivatives.
struct QuatJet {
  Quat v, d, dd;
};

inline QuatJet negate(const QuatJet& a) noexcept { return {-1.0 * a.v, -1.0 * a.d, -1.0 * a.dd}; }
inline QuatJet difference(const QuatJet& a, const QuatJet& b) noexcept {
  return {a.v + (-1.0 * b.v), a.d + (-1.0 * b.d), a.dd + (-1.0 * b.dd)};
}
inline QuatJet add(const QuatJet& a, const QuatJet& b) noexcept { return {a.v + b.v, a.d + b.d, a.dd + b.dd}; }
// Scalar jet times quaternion jet (Leibniz).
inline QuatJet scale(Jet k, const QuatJet& a) noexcept {
  return {k.v * a.v, k.d * a.v + k.v * a.d, k.dd * a.v + (2.0 * k.d) * a.d + k.v * a.dd};
}
// |a|^2 as a jet: (a . a)' = 2 a . a', (a . a)'' = 2 a' . a' + 2 a . a''.
inline Jet norm2(const QuatJet& a) noexcept {
  return {dot(a.v, a.v), 2.0 * dot(a.v, a.d), 2.0 * (dot(a.d, a.d) + dot(a.v, a.dd))};
}

}  // namespace rotrax::plan_detail
