// Joint rate limits in the time warp (joint_timing.hpp): collocation lines, the sampled check and
// the tightening rounds.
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
constexpr std::size_t kSamples = 8;      // check samples per grid interval, between them (else 2 M)
constexpr double kPerScale = 8.0;        // collocation intervals per singularity-sine of turning
constexpr std::size_t kMaxCollocation = 512;
constexpr int kRounds = 16;  // tightening rounds before giving up
// A grid interval whose samples come within kSlack / 2 of a limit (or exceed it) by the ratio rho
// is tightened by rho (1 + kSlack): the slack covers what lies between its samples.
constexpr double kSlack = 2e-3;
constexpr double kTighten = 1.0 / (1.0 + 0.5 * kSlack);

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

// Ratio of the joints' rates at a state to their limits: max over joints of |v| / V and
// sqrt(|acc| / A) (what a uniform slow-down would have to divide the rate by).
double joint_ratio(const JointRateLimits& j, const ChainRates& r) {
  double rho = 0.0;
  for (std::size_t i = 0; i < j.joints; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (j.velocity[i] > 0.0) rho = std::max(rho, std::abs(r.rate[k]) / j.velocity[i]);
    if (j.acceleration[i] > 0.0) rho = std::max(rho, std::sqrt(std::abs(r.accel[k]) / j.acceleration[i]));
  }
  return rho;
}

// The largest joint_ratio at `count` samples strictly inside plan times [t0, t1] of trajectory tr,
// grid interval i of K (for messages).
double sampled_ratio(const Trajectory& tr, const JointRateLimits& j, double t0, double t1, std::size_t count,
                     std::size_t i, std::size_t k) {
  double rho = 0.0;
  for (std::size_t c = 0; c < count; ++c) {
    const double v = (static_cast<double>(c) + 0.5) / static_cast<double>(count);
    const State st = tr.at(t0 + v * (t1 - t0));
    ChainRates r;
    if (!chain_rates(j.chain, st.q, st.omega, st.alpha, r)) {
      singular(j, i / k, (static_cast<double>(i % k) + v) / static_cast<double>(k), r.sine);
    }
    rho = std::max(rho, joint_ratio(j, r));
  }
  return rho;
}

}  // namespace

bool joints_within(const Trajectory& tr, const JointRateLimits& joints, std::size_t k) {
  const auto& kt = tr.knot_times();
  for (std::size_t n = 0; n + 1 < kt.size(); ++n) {
    const double h = (kt[n + 1] - kt[n]) / static_cast<double>(k);
    for (std::size_t j = 0; j < k; ++j) {
      const double t0 = kt[n] + static_cast<double>(j) * h;
      // As the collocation: more samples where the path turns much for its distance from the singularity.
      double sine = 1.0, turn = 0.0;
      for (int e = 0; e < 2; ++e) {
        const State st = tr.at(t0 + e * h);
        ChainRates r;
        (void)chain_rates(joints.chain, st.q, st.omega, st.alpha, r);
        sine = std::min(sine, r.sine);
        turn = std::max(turn, st.omega.norm() * h);
      }
      const double want = std::ceil(2.0 * kPerScale * turn / std::max(sine, kGimbalLockMargin));
      const auto count =
          static_cast<std::size_t>(std::clamp(want, static_cast<double>(kSamples), 2.0 * kMaxCollocation));
      if (sampled_ratio(tr, joints, t0, t0 + h, count, n * k + j, k) > kTighten) return false;
    }
  }
  return true;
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
  std::vector<std::size_t> samples(m, kSamples);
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
      samples[i] = 2 * mm;
    }
  }
  col_first[m] = col.size();
  std::vector<double> scale(m, 1.0);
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
    // The check: samples between the collocation points of every grid interval, on the warped
    // trajectory as the sampler evaluates it.
    const Trajectory tr(g, *map);
    bool ok = true;
    double worst = 0.0;
    std::size_t worst_i = 0;
    for (std::size_t i = 0; i < m; ++i) {
      const double rho = sampled_ratio(tr, joints, map->t[i], map->t[i + 1], samples[i], i, k);
      if (rho > worst) {
        worst = rho;
        worst_i = i;
      }
      if (rho > kTighten) {
        ok = false;
        scale[i] /= rho * (1.0 + kSlack);
      }
    }
    if (ok) return map;
    if (round + 1 == kRounds) {
      throw PlanError(where(worst_i / k, (static_cast<double>(worst_i % k) + 0.5) * d) +
                      ": the timing could not keep the joints within max_velocity / max_acceleration (sampled " +
                      num(worst) + " x a limit after " + std::to_string(kRounds) +
                      " rounds); move the waypoints away from the mount's singularity");
    }
  }
  return std::nullopt;
}

}  // namespace rotrax
