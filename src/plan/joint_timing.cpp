// Joint rate limits in the timing (joint_timing.hpp): collocation lines, the certified check and
// the tightening rounds of the warp, and the scale of a whole segment.
#include "joint_timing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

#include "rotrax/control/joint_mapping.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/plan/trajectory.hpp"
#include "warp_detail.hpp"

namespace rotrax {
namespace {

constexpr std::size_t kCollocation = 4;  // collocation intervals per grid interval (5 points)
constexpr double kPerScale = 8.0;        // collocation intervals per singularity-sine of turning
constexpr std::size_t kMaxCollocation = 512;
constexpr int kRounds = 16;  // tightening rounds before giving up
// The collocation lines start kSlack below the limits (room for what lies between the points);
// a grid interval whose certified ratio rho exceeds 1 is tightened by rho (1 + kSlack).
constexpr double kSlack = 2e-3;
// The certificates: decided against the limit (ratio 1), or refined until the bound is within
// kTol of the attained value (then it is what a segment is scaled or an interval tightened by).
constexpr double kTol = 1e-3;
constexpr double kSineOfMargin = 0.9999998 * kGimbalLockMargin;  // sin(1e-3) = 1e-3 (1 - 1.7e-7)

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string where(std::size_t n, double u) {
  return "segment " + std::to_string(n) + " (waypoints " + std::to_string(n) + " -> " + std::to_string(n + 1) + ", " +
         num(100.0 * u) + " % of the way)";
}

[[noreturn]] void singular(const JointRateLimits& j, std::size_t n, double u, double sine) {
  const std::string at = j.chain.proper() ? "0 or 180 degrees" : "+-90 degrees";
  throw PlanError(where(n, u) + ": the path passes " + num(std::asin(std::min(1.0, sine)) * 180.0 / 3.14159265358979) +
                  " degrees from the mount's singularity (the chain's middle angle, joint '" + j.name[1] + "', at " +
                  at + "), closer than " + num(kGimbalLockMargin) +
                  " rad: the joint rates are unbounded there and no timing keeps them within max_velocity / "
                  "max_acceleration; move a waypoint away from it");
}

// The joints' rates at one point: v_g, a_g per joint (sign dropped: the limits are on |.|).
struct Colloc {
  double s = 0.0;
  std::array<double, 3> v{}, a{};
};

joint_bounds::RatioQuery query() {
  joint_bounds::RatioQuery q;
  q.limit = 1.0;
  q.rel_tol = kTol;
  q.singular_below = kSineOfMargin;
  return q;
}

// A certified ratio, or the refusal: singular (u in segment n, or in grid interval i of K) or not certified.
double checked(const joint_bounds::RatioResult& r, const JointRateLimits& j, std::size_t n, double u) {
  if (r.singular) singular(j, n, u, r.sine);
  if (!std::isfinite(r.upper)) {
    throw PlanError(where(n, u) + ": the joint rates could not be bounded there (the path comes within " +
                    num(std::asin(std::min(1.0, r.sine))) +
                    " rad of the mount's singularity); move a waypoint away from it");
  }
  return r.upper;
}

}  // namespace

double joint_scale(const Trajectory& tr, std::size_t n, const JointRateLimits& joints) {
  const joint_bounds::RatioResult r = segment_joint_ratio(tr, n, joints, query());
  return checked(r, joints, n, r.u);
}

bool joints_within(const Trajectory& tr, const JointRateLimits& joints) {
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    if (joint_scale(tr, n, joints) > 1.0) return false;
  }
  return true;
}

std::optional<JointBreach> joint_breach(const Trajectory& tr, const JointRateLimits& joints) {
  // Decided against sqrt(1 + 1e-9) (the acceleration's share of the ratio is a square root), refined
  // to 1e-9 where it binds: a segment passes only on a certified bound within the limits.
  joint_bounds::RatioQuery q = query();
  q.limit = std::sqrt(1.0 + 1e-9);
  q.rel_tol = 1e-9;
  for (std::size_t n = 0; n < tr.segment_count(); ++n) {
    const joint_bounds::RatioResult r = segment_joint_ratio(tr, n, joints, q);
    if (checked(r, joints, n, r.u) <= q.limit) continue;
    // Beyond, or not certified within: name the joint and the rate that is largest where the
    // attained value is (the state the trajectory itself evaluates there).
    const double t0 = tr.knot_times()[n], h = tr.knot_times()[n + 1] - t0;
    const State st = tr.segment_state(n, r.u);
    ChainRates c;
    JointBreach b;
    b.segment = n;
    b.t = t0 + h * r.u;
    b.bound = r.upper;
    if (!chain_rates(joints.chain, st.q, st.omega, st.alpha, c)) singular(joints, n, r.u, c.sine);
    double worst = -1.0;
    for (std::size_t i = 0; i < joints.joints; ++i) {
      const auto e = static_cast<Eigen::Index>(i);
      if (const double v = joints.velocity[i]; v > 0.0 && std::abs(c.rate[e]) / v > worst) {
        worst = std::abs(c.rate[e]) / v;
        b = {n, i, false, b.t, std::abs(c.rate[e]), v, r.upper};
      }
      if (const double a = joints.acceleration[i]; a > 0.0 && std::sqrt(std::abs(c.accel[e]) / a) > worst) {
        worst = std::sqrt(std::abs(c.accel[e]) / a);
        b = {n, i, true, b.t, std::abs(c.accel[e]), a, r.upper};
      }
    }
    return b;
  }
  return std::nullopt;
}

std::optional<JointRateLimits> joint_rate_limits(const Mount& mount) {
  const JointMapping map(mount);
  JointRateLimits j;
  j.chain = map.chain();
  j.joints = map.size();
  bool any = false;
  for (std::size_t i = 0; i < j.joints; ++i) {
    j.velocity[i] = mount.joints[i].max_velocity;
    j.acceleration[i] = mount.joints[i].max_acceleration;
    j.name[i] = mount.joints[i].name;
    any = any || j.velocity[i] > 0.0 || j.acceleration[i] > 0.0;
  }
  if (!any) return std::nullopt;
  return j;
}

bool chain_rates(EulerConvention chain, const Eigen::Quaterniond& q, const Eigen::Vector3d& omega,
                 const Eigen::Vector3d& alpha, ChainRates& out) noexcept {
  const Eigen::Vector3d e = to_euler(q, chain).angles;
  out.sine = singularity_sine(e[1], chain);
  if (euler_rates(e, chain, omega, out.rate)) return false;
  const Eigen::Matrix3d jac = euler_rate_jacobian(e, chain);
  const Eigen::Vector3d c0 = jac.col(0), c1 = jac.col(1), c2 = jac.col(2);
  const Eigen::Vector3d& d = out.rate;
  const Eigen::Vector3d rhs = alpha - d[0] * d[1] * c0.cross(c1) - d[2] * (d[0] * c0 + d[1] * c1).cross(c2);
  return !euler_rates(e, chain, rhs, out.accel);
}

std::optional<TimeMap> plan_joint_time_map(const Trajectory& g, double w, double a, double max_rate, std::size_t k,
                                           const JointRateLimits& joints) {
  const std::size_t n_seg = g.segment_count(), m = n_seg * k;
  const double d = 1.0 / static_cast<double>(k);
  // Collocation: per grid interval M + 1 points, each in its own segment's geometry. M = kCollocation,
  // or more where the path comes near the singularity: the joint rates vary on the scale of the
  // singularity sine there (pan rate ~ |omega| / sine), so M grows with the interval's turning angle
  // over the least sine seen (kPerScale points per scale, at most kMaxCollocation).
  std::vector<Colloc> col;
  std::vector<std::size_t> col_first(m + 1, 0);
  auto point = [&](std::size_t n, double u, double s, double& sine) {
    const State st = g.geometry_state(n, u);
    ChainRates r;
    if (!chain_rates(joints.chain, st.q, st.omega, st.alpha, r)) singular(joints, n, u, r.sine);
    Colloc p;
    p.s = s;
    for (std::size_t q = 0; q < joints.joints; ++q) {
      p.v[q] = r.rate[static_cast<Eigen::Index>(q)];
      p.a[q] = r.accel[static_cast<Eigen::Index>(q)];
    }
    sine = std::min(sine, r.sine);
    return std::pair<Colloc, double>(p, st.omega.norm());
  };
  for (std::size_t i = 0; i < m; ++i) {
    const std::size_t n = i / k, j = i % k;
    const double h = g.nominal_duration(n);
    col_first[i] = col.size();
    double sine = 1.0, turn = 0.0;
    for (std::size_t c = 0; c <= kCollocation; ++c) {
      const double s = static_cast<double>(c) / static_cast<double>(kCollocation);
      const auto [p, w_g] = point(n, std::min(1.0, (static_cast<double>(j) + s) * d), s, sine);
      col.push_back(p);
      turn = std::max(turn, w_g * h * d);
    }
    const double want = std::ceil(kPerScale * turn / std::max(sine, kGimbalLockMargin));
    if (want > static_cast<double>(kCollocation)) {
      const auto mm = static_cast<std::size_t>(std::min(want, static_cast<double>(kMaxCollocation)));
      col.resize(col_first[i]);
      for (std::size_t c = 0; c <= mm; ++c) {
        const double s = static_cast<double>(c) / static_cast<double>(mm);
        col.push_back(point(n, std::min(1.0, (static_cast<double>(j) + s) * d), s, sine).first);
      }
    }
  }
  col_first[m] = col.size();
  std::vector<double> scale(m, 1.0 / (1.0 + kSlack));
  ExtraLines extra;
  for (int round = 0; round < kRounds; ++round) {
    extra.lines.clear();
    extra.first.assign(m + 1, 0);
    for (std::size_t i = 0; i < m; ++i) {
      extra.first[i] = extra.lines.size();
      const double kq = 1.0 / (2.0 * g.nominal_duration(i / k) * d);  // d2tau/dt2 per unit (x_i+1 - x_i)
      for (std::size_t c = col_first[i]; c < col_first[i + 1]; ++c) {
        const Colloc& p = col[c];
        for (std::size_t q = 0; q < joints.joints; ++q) {
          if (const double v = joints.velocity[q] * scale[i]; v > 0.0) {
            const double v2 = p.v[q] * p.v[q];
            extra.lines.push_back({v2 * (1.0 - p.s), v2 * p.s, v * v});
          }
          if (const double acc = joints.acceleration[q] * scale[i] * scale[i]; acc > 0.0) {
            // +-(a_g x + v_g k) <= A with x = (1 - s) x_i + s x_i+1, k = kq (x_i+1 - x_i).
            const double cp = p.a[q] * (1.0 - p.s) - p.v[q] * kq, cy = p.a[q] * p.s + p.v[q] * kq;
            extra.lines.push_back({cp, cy, acc});
            extra.lines.push_back({-cp, -cy, acc});
          }
        }
      }
    }
    extra.first[m] = extra.lines.size();
    std::optional<TimeMap> map = plan_time_map(g, w, a, max_rate, k, &extra);
    if (!map) return std::nullopt;
    // The certificate of every grid interval, on the map as the trajectory evaluates it.
    bool ok = true;
    double worst = 0.0;
    std::size_t worst_i = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const joint_bounds::RatioResult r = warped_joint_ratio(g, *map, i, joints, query());
      const double rho = checked(r, joints, i / k, (static_cast<double>(i % k) + r.u) * d);
      if (rho > worst) {
        worst = rho;
        worst_i = i;
      }
      if (rho > 1.0) {
        ok = false;
        scale[i] /= rho * (1.0 + kSlack);
      }
    }
    if (ok) return map;
    if (round + 1 == kRounds) {
      throw PlanError(
          where(worst_i / k, (static_cast<double>(worst_i % k) + 0.5) * d) +
          ": the timing could not keep the joints within max_velocity / max_acceleration (certified bound " +
          num(worst) + " x a limit after " + std::to_string(kRounds) +
          " rounds); move the waypoints away from the mount's singularity");
    }
  }
  return std::nullopt;
}

}  // namespace rotrax
