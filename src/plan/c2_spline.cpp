// C2 rotation-vector spline: rate equations and their block tridiagonal solve (the evaluation of a
// segment is in c2_eval.hpp). The derivation is in include/rotrax/plan/c2_spline.hpp; the code
// follows it term by term.
#include "rotrax/plan/c2_spline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "c2_eval.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/trig_kernels.hpp"

namespace rotrax::c2 {
namespace {

using detail::Coefficients;
using detail::coefficients;
using detail::motion;

inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) noexcept {
  Eigen::Matrix3d k;
  k << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return k;
}

// g(theta) of A = I + K/2 + g K^2.
inline double inverse_g(double x) noexcept {
  if (x < 1e-2) return 1.0 / 12.0 + x * (1.0 / 720.0 + x * (1.0 / 30240.0 + x / 1209600.0));
  const double theta = std::sqrt(x);
  return 1.0 / x - std::cos(0.5 * theta) / (2.0 * theta * std::sin(0.5 * theta));
}

}  // namespace

Eigen::Matrix3d right_jacobian(const Eigen::Vector3d& r) noexcept {
  const Coefficients k = coefficients(r.squaredNorm());
  const Eigen::Matrix3d K = skew(r);
  return Eigen::Matrix3d::Identity() - k.a * K + k.b * K * K;
}

Eigen::Matrix3d right_jacobian_inverse(const Eigen::Vector3d& r) noexcept {
  const Eigen::Matrix3d K = skew(r);
  return Eigen::Matrix3d::Identity() + 0.5 * K + inverse_g(r.squaredNorm()) * K * K;
}

Motion rotvec_motion(const Eigen::Vector3d& r, const Eigen::Vector3d& v, const Eigen::Vector3d& vd,
                     const Eigen::Vector3d& vdd) noexcept {
  return motion(r, v, vd, vdd, coefficients(r.squaredNorm()));
}

Motion evaluate(const Segment& s, double u) noexcept { return detail::evaluate(s, u); }

namespace {

// R(q) times rho, a and b (Segment: the coefficients in world axes). Not inlined: it keeps the
// build's final loop small enough for the compiler to inline the helpers above it.
struct WorldEnds {
  Eigen::Vector3d rho, a, b;
};
[[gnu::noinline]] WorldEnds world_ends(const Eigen::Quaterniond& q, const Eigen::Vector3d& rho,
                                       const Eigen::Vector3d& a, const Eigen::Vector3d& b) noexcept {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return {r * rho, r * a, r * b};
}

// Per segment: what the rate equations need (A = J_r^-1 applied as I + K/2 + g K^2).
struct Chord {
  Eigen::Vector3d rho;  // rotvec(q_n^* q_{n+1}) [rad]
  double h;             // [s]
  double a, b, A1, B1, g;
};

inline Eigen::Vector3d apply_j(const Chord& c, const Eigen::Vector3d& w) noexcept {
  const Eigen::Vector3d rw = c.rho.cross(w);
  return w - c.a * rw + c.b * c.rho.cross(rw);
}
inline Eigen::Vector3d apply_a(const Chord& c, const Eigen::Vector3d& w) noexcept {
  const Eigen::Vector3d rw = c.rho.cross(w);
  return w + 0.5 * rw + c.g * c.rho.cross(rw);
}
// J = I - a K + b K^2 and A = I + K/2 + g K^2 as matrices, with K^2 = rho rho^T - |rho|^2 I.
inline Eigen::Matrix3d matrix_j(const Chord& c) noexcept {
  const Eigen::Matrix3d K = skew(c.rho);
  return (1.0 - c.b * c.rho.squaredNorm()) * Eigen::Matrix3d::Identity() - c.a * K + c.b * (c.rho * c.rho.transpose());
}
inline Eigen::Matrix3d matrix_a(const Chord& c) noexcept {
  const Eigen::Matrix3d K = skew(c.rho);
  return (1.0 - c.g * c.rho.squaredNorm()) * Eigen::Matrix3d::Identity() + 0.5 * K + c.g * (c.rho * c.rho.transpose());
}
// Delta(rho, v) = J'(rho, v) v (quadratic in v) and its derivative along e.
inline Eigen::Vector3d delta(const Chord& c, const Eigen::Vector3d& v) noexcept {
  const double s = c.rho.dot(v);
  const Eigen::Vector3d rv = c.rho.cross(v);
  return -c.A1 * s * rv + c.B1 * s * c.rho.cross(rv) + c.b * v.cross(rv);
}
// d Delta / d v: with w = rho x v, d(s w)/dv = w rho^T + s K, d(s rho x w)/dv = (rho x w) rho^T + s K^2,
// d(v x w)/dv = -[w]x + [v]x K and [v]x K = rho v^T - s I.
inline Eigen::Matrix3d delta_jacobian(const Chord& c, const Eigen::Vector3d& v) noexcept {
  const Eigen::Vector3d& r = c.rho;
  const double s = r.dot(v), x = r.squaredNorm();
  const Eigen::Vector3d rv = r.cross(v);
  const Eigen::Vector3d m = -c.A1 * rv + c.B1 * r.cross(rv);  // the columns' common rho^T factor
  Eigen::Matrix3d d = m * r.transpose() + c.b * (r * v.transpose()) + (c.B1 * s) * (r * r.transpose());
  d.diagonal().array() -= c.B1 * s * x + c.b * s;
  d += skew(-c.A1 * s * r - c.b * rv);
  return d;
}

// One unknown rate's row of the Newton system (fixed parts) and its factorization.
struct Row {
  double diag;                   // the scalar part of the diagonal block [1/s]
  Eigen::Vector3d rhs;           // 6 rho / h^2 terms (12 next to a rest quartic) [rad/s^2]
  double lower, upper;           // 2/h coefficients of J_{k-1} w_{k-1} and A_k w_{k+1} (0: none)
  Eigen::Matrix3d inv, upper_c;  // S_j^-1 and C_j = S_j^-1 U_j of the block elimination
  Eigen::Vector3d y;
};

// The build's working memory (chords, rates, rows), kept per thread between builds: fresh pages
// for its ~320 bytes per knot cost about a fifth of a 100 000-knot plan in page faults (measured
// with glibc's mmap and trim thresholds raised: 110 -> 91 ms). Moved into the build's own vectors
// for a build and back after it, unless the build needed more than kKeep bytes of it (released).
struct Scratch {
  std::vector<Chord> ch;
  std::vector<Eigen::Vector3d> w;
  std::unique_ptr<Row[]> row;
  std::size_t rows = 0;  // row's size
};
constexpr std::size_t kKeep = std::size_t{64} << 20;

Scratch& scratch() {
  thread_local Scratch s;
  return s;
}

// One build's vectors (locals, so that the build's loops need not reload a thread_local's).
struct ScratchLease {
  explicit ScratchLease(std::size_t knots)
      : keep(knots * (sizeof(Chord) + sizeof(Row) + sizeof(Eigen::Vector3d)) <= kKeep),
        ch(std::move(scratch().ch)),
        w(std::move(scratch().w)),
        row(std::move(scratch().row)),
        rows(std::exchange(scratch().rows, 0)) {}
  ScratchLease(const ScratchLease&) = delete;
  ScratchLease& operator=(const ScratchLease&) = delete;
  ~ScratchLease() {
    if (!keep) return;
    Scratch& s = scratch();
    s.ch = std::move(ch);
    s.w = std::move(w);
    s.row = std::move(row);
    s.rows = rows;
  }
  bool keep;
  std::vector<Chord> ch;
  std::vector<Eigen::Vector3d> w;
  std::unique_ptr<Row[]> row;
  std::size_t rows;  // row's size
};

}  // namespace

namespace {

// build() without (kGuessed false) and with the caller's guess: two instantiations, so that the
// usual one is the code it was before the guess existed.
template <bool kGuessed>
std::vector<Segment> build_from(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& t, EndRule ends,
                                BuildReport* report, const std::vector<Eigen::Vector3d>* guess) {
  const std::size_t n_knots = q.size();
  if (n_knots < 2 || t.size() != n_knots) throw std::invalid_argument("c2: needs >= 2 waypoints with one time each");
  const std::size_t n_seg = n_knots - 1;
  ScratchLease lease(n_knots);
  std::vector<Chord>& ch = lease.ch;
  ch.resize(n_seg);         // every field is written below
  double chord_rate = 0.0;  // largest |rho| / h [rad/s]
  for (std::size_t i = 0; i < n_seg; ++i) {
    Chord& c = ch[i];
    c.h = t[i + 1] - t[i];
    Eigen::Quaterniond d = q[i].conjugate() * q[i + 1];
    if (d.w() < 0.0) d.coeffs() = -d.coeffs();
    c.rho = 2.0 * rotrax::log(d);
    const double x = c.rho.squaredNorm();
    const Coefficients k = coefficients(x);
    c.a = k.a;
    c.b = k.b;
    c.A1 = k.A1;
    c.B1 = k.B1;
    // g of A = I + K/2 + g K^2 from the half-angle sine and cosine already at hand (inverse_g).
    // (2 theta sin(theta/2) = 2 x sinc_half with sinc_half = sin(theta/2) / theta.)
    c.g = x < 1e-2 ? inverse_g(x) : 1.0 / x - k.half_cos / (2.0 * x * k.sinc_half);
    chord_rate = std::max(chord_rate, std::sqrt(x) / c.h);
  }
  const bool rest = ends == EndRule::rest;
  // Quartic (rest) segments: the first starts at rest, the last ends at rest.
  const auto rest_start = [&](std::size_t i) { return rest && i == 0; };
  const auto rest_end = [&](std::size_t i) { return rest && i + 1 == n_seg; };

  // Rates at the knots; the unknown ones are knots lo..hi (the others are fixed by the end rule).
  std::vector<Eigen::Vector3d>& w = lease.w;
  w.assign(n_knots, Eigen::Vector3d::Zero());
  std::size_t lo = 1, hi = n_seg - 1;  // inclusive; empty when hi < lo
  if (ends == EndRule::chord) {
    w[0] = ch[0].rho / ch[0].h;
    w[n_seg] = ch[n_seg - 1].rho / ch[n_seg - 1].h;
  } else if (ends == EndRule::natural) {
    lo = 0;
    hi = n_seg;
  }
  // Initial guess: the mean chord rate of the neighbouring segments, or the caller's.
  for (std::size_t k = lo; k <= hi && k <= n_seg; ++k) {
    if (k == 0) {
      w[k] = ch[0].rho / ch[0].h;
    } else if (k == n_seg) {
      w[k] = ch[n_seg - 1].rho / ch[n_seg - 1].h;
    } else {
      w[k] = (ch[k - 1].rho + ch[k].rho) / (ch[k - 1].h + ch[k].h);
    }
  }
  if constexpr (kGuessed) {
    for (std::size_t k = lo; k <= hi && k <= n_seg; ++k) w[k] = (*guess)[k];
  }

  BuildReport rep;
  if (hi >= lo && hi <= n_seg) {
    const std::size_t m = hi - lo + 1;
    // Default-initialized, kept between builds (Scratch; every field is written before it is read:
    // the fixed parts below, the factors in the first pass, which always refactors).
    if (lease.rows < m) {
      lease.rows = 0;  // (if new throws, no size without rows goes back to the scratch)
      lease.row.reset();
      lease.row.reset(new Row[m]);
      lease.rows = m;
    }
    Row* const row = lease.row.get();
    for (std::size_t j = 0; j < m; ++j) {
      const std::size_t k = lo + j;
      Row& r = row[j];
      r.diag = 0.0;
      r.rhs.setZero();
      r.lower = r.upper = 0.0;
      if (k >= 1) {  // left segment k-1
        const Chord& c = ch[k - 1];
        const bool q4 = rest_start(k - 1);
        r.diag += (q4 ? 6.0 : 4.0) / c.h;
        r.rhs += (q4 ? 12.0 : 6.0) / (c.h * c.h) * c.rho;
        if (!q4) r.lower = 2.0 / c.h;
      }
      if (k + 1 <= n_seg) {  // right segment k
        const Chord& c = ch[k];
        const bool q4 = rest_end(k);
        r.diag += (q4 ? 6.0 : 4.0) / c.h;
        r.rhs += (q4 ? 12.0 : 6.0) / (c.h * c.h) * c.rho;
        if (!q4) r.upper = 2.0 / c.h;
      }
    }
    // F_k(w) = lower J_{k-1} w_{k-1} + diag w_k + upper A_k w_{k+1} + Delta(rho_{k-1}, A_{k-1} w_k) - rhs
    // (fixed end rates enter through w itself). The Newton matrix: blocks lower J_{k-1} (when
    // w_{k-1} is unknown), diag I + G_k with G_k = d Delta / d w_k, upper A_k (when w_{k+1} is).
    const double tolerance = kRateTolerance * std::max(chord_rate, 1e-300);
    // From the caller's guess, the first step is compared with kNewtonUntil only (no previous
    // change: infinity here, read only by the refactor decision after the first step).
    double previous_change = kGuessed ? std::numeric_limits<double>::infinity() : 0.0;
    bool refactor = true;
    Eigen::Matrix3d a_left = Eigen::Matrix3d::Identity();  // A of the segment left of the current row
    for (;;) {
      // Forward: the residual, (when refactoring) S_j = D_j - L_j C_{j-1}, and y_j = S_j^-1 (-F_j - L_j y_{j-1}).
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t k = lo + j;
        Row& r = row[j];
        Eigen::Vector3d f = r.diag * w[k] - r.rhs;
        if (r.lower != 0.0) f += r.lower * apply_j(ch[k - 1], w[k - 1]);
        if (r.upper != 0.0) f += r.upper * apply_a(ch[k], w[k + 1]);
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        if (k >= 1) {
          v = apply_a(ch[k - 1], w[k]);
          f += delta(ch[k - 1], v);
        }
        const bool coupled = j > 0 && r.lower != 0.0;
        if (refactor) {
          Eigen::Matrix3d S = r.diag * Eigen::Matrix3d::Identity();
          if (k >= 1) {
            if (j == 0) a_left = matrix_a(ch[k - 1]);
            S.noalias() += delta_jacobian(ch[k - 1], v) * a_left;
          }
          if (coupled) S.noalias() -= r.lower * (matrix_j(ch[k - 1]) * row[j - 1].upper_c);
          r.inv = S.inverse();
          if (k + 1 <= n_seg) a_left = matrix_a(ch[k]);  // A_k: this row's upper block, the next row's G
          if (r.upper != 0.0 && j + 1 < m) {
            r.upper_c.noalias() = r.inv * (r.upper * a_left);
          } else {
            r.upper_c.setZero();
          }
        }
        if (coupled) f += r.lower * apply_j(ch[k - 1], row[j - 1].y);
        r.y = -(r.inv * f);
      }
      if (refactor) ++rep.factorizations;
      // Back: delta_j = y_j - C_j delta_{j+1}; w += delta.
      double change = 0.0;
      Eigen::Vector3d next = Eigen::Vector3d::Zero();
      for (std::size_t jj = m; jj-- > 0;) {
        const Eigen::Vector3d d = jj + 1 < m ? Eigen::Vector3d(row[jj].y - row[jj].upper_c * next) : row[jj].y;
        change = std::max(change, d.cwiseAbs().maxCoeff());
        w[lo + jj] += d;
        next = d;
      }
      ++rep.iterations;
      rep.last_change = change;
      if (!std::isfinite(change)) break;
      // A chord step contracts the error by about rate = change / previous change, so the error
      // left is about change * rate / (1 - rate) (the a-posteriori bound of a contraction).
      const double rate = refactor || previous_change == 0.0 ? 1.0 : change / previous_change;
      rep.remaining = rate < 0.5 ? change * rate / (1.0 - rate) : change;
      if (change <= tolerance || rep.remaining <= tolerance || rep.iterations >= kMaxIterations) break;
      // Newton (refactor) while far from the solution or when the frozen matrix contracts too
      // slowly; a chord step (the same factors) once the change is small.
      refactor = change > kNewtonUntil * chord_rate || change > 0.25 * previous_change;
      previous_change = change;
    }
    if (!(rep.last_change <= tolerance || rep.remaining <= tolerance)) {
      throw std::invalid_argument("c2: the angular-rate equations did not converge after " +
                                  std::to_string(rep.iterations) +
                                  " iterations (rotations close to 180 degrees in short segments): add waypoints "
                                  "between them or use method: bezier");
    }
  }
  if (report != nullptr) *report = rep;

  std::vector<Segment> seg(n_seg);
  for (std::size_t i = 0; i < n_seg; ++i) {
    Segment& s = seg[i];
    const Chord& c = ch[i];
    s.base = q[i];
    s.h = c.h;
    // The end conditions in world axes (Segment): the coefficients are linear in them.
    const WorldEnds e = world_ends(q[i], c.rho, c.h * w[i], c.h * apply_a(c, w[i + 1]));
    const Eigen::Vector3d &P = e.rho, &a = e.a, &b = e.b;  // r(1), r'(0) and r'(1) in u
    for (auto& x : s.c) x.setZero();
    if (rest_start(i) && rest_end(i)) {  // rho (10 u^3 - 15 u^4 + 6 u^5)
      s.c[2] = 10.0 * P;
      s.c[3] = -15.0 * P;
      s.c[4] = 6.0 * P;
    } else if (rest_start(i)) {  // r(0) = r'(0) = r''(0) = 0
      s.c[2] = 4.0 * P - b;
      s.c[3] = b - 3.0 * P;
    } else if (rest_end(i)) {  // r'(1) = r''(1) = 0
      s.c[0] = a;
      s.c[1] = 6.0 * P - 3.0 * a;
      s.c[2] = 3.0 * a - 8.0 * P;
      s.c[3] = 3.0 * P - a;
    } else {  // Hermite cubic
      s.c[0] = a;
      s.c[1] = 3.0 * P - 2.0 * a - b;
      s.c[2] = a + b - 2.0 * P;
    }
  }
  return seg;
}

}  // namespace

std::vector<Segment> build(const std::vector<Eigen::Quaterniond>& q, const std::vector<double>& t, EndRule ends,
                           BuildReport* report, const std::vector<Eigen::Vector3d>* guess) {
  if (guess != nullptr && guess->size() == q.size()) return build_from<true>(q, t, ends, report, guess);
  return build_from<false>(q, t, ends, report, nullptr);
}

}  // namespace rotrax::c2
