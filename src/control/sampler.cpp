// Fixed-rate sampling (see sampler.hpp). Tick k is at k / rate_hz, computed by one division (no
// accumulated sum), for all k with k / rate_hz < duration; one more tick lands on the duration.
#include "rotrax/control/sampler.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "rotrax/plan/bounds.hpp"
#include "rotrax/plan/plan.hpp"

namespace rotrax {

Sampler::Sampler(Trajectory trajectory, SamplerOptions options)
    : Sampler(std::make_shared<const Trajectory>(std::move(trajectory)), std::move(options)) {}

Sampler::Sampler(std::shared_ptr<const Trajectory> trajectory, SamplerOptions options)
    : trajectory_(std::move(trajectory)), options_(std::move(options)) {
  if (!trajectory_) throw std::invalid_argument("a sampler needs a trajectory (got none)");
  const double rate = options_.rate_hz;
  if (!std::isfinite(rate) || !(rate > 0.0)) throw std::invalid_argument("the sampling rate must be finite and > 0");
  if (options_.mount) {
    if (options_.mount->joints.size() > kMaxAxes) throw std::invalid_argument("too many joints for a setpoint");
    joints_.emplace(*options_.mount);
  }
  // Smallest m with m / rate >= duration: ticks 0 .. m-1 lie strictly before the duration.
  const double d = trajectory_->duration();
  const double guess = std::ceil(d * rate);
  if (!(guess <= bounds::kMaxTicks)) {
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "trajectory.rate_hz: %.6g Hz over the plan's %.6g s is %.6g ticks, above the bound %.6g ticks "
                  "(README \"Bounds\")",
                  rate, d, guess, bounds::kMaxTicks);
    throw std::invalid_argument(buf);
  }
  auto m = static_cast<std::size_t>(guess);
  while (m > 0 && static_cast<double>(m - 1) / rate >= d) --m;
  while (static_cast<double>(m) / rate < d) ++m;
  ticks_ = m;
}

double Sampler::tick_time(std::size_t k) const noexcept {
  if (k >= ticks_) return trajectory_->duration();
  return static_cast<double>(k) / options_.rate_hz;
}

Setpoint Sampler::at(double t, const Setpoint* previous) const noexcept {
  const double d = trajectory_->duration();
  const double tc = t > d ? d : (t > 0.0 ? t : 0.0);  // NaN -> 0
  return to_setpoint(tc, trajectory_->at(tc), options_.euler, joints_ ? &*joints_ : nullptr, previous);
}

Setpoint to_setpoint(double t, const State& s, EulerConvention euler, const JointMapping* joints,
                     const Setpoint* previous) noexcept {
  Setpoint sp;
  sp.t = t;
  sp.q = s.q;
  if (previous != nullptr && previous->q.dot(sp.q) < 0.0) sp.q.coeffs() = -sp.q.coeffs();
  sp.omega = s.omega;
  sp.alpha = s.alpha;
  sp.jerk = s.jerk;
  // One decomposition serves the setpoint's Euler angles and, when the mount's chain is the same
  // convention (the usual pan-tilt: ZYX), the joints; it also gives the angles' sines and cosines,
  // so the rates below need no trigonometric call.
  const bool shared = joints != nullptr && joints->chain() == euler;
  const std::size_t n = joints != nullptr ? joints->size() : 0;
  const double* prev =
      previous != nullptr && joints != nullptr && previous->joint_count == n ? previous->joint_pos.data() : nullptr;
  // Shared, with both previous values: the decomposition and both nearest equivalents in one call
  // (angles whose previous values agree are computed once), and the joints' rates from the Euler
  // rates: away from the damped zone they are the same closed form on sines and cosines that differ
  // only by exact sign changes, so equal bit for bit (the middle rate negated between the two triples).
  const bool both = shared && previous != nullptr && prev != nullptr;
  NearestTriple ne, nj;
  EulerTrig principal_trig;
  EulerAngles principal;
  if (both) {
    nearest_equivalents(sp.q, euler, previous->euler, joints->chain_previous(prev), ne, nj);
  } else {
    principal = to_euler(sp.q, euler, principal_trig);
    ne = NearestTriple{principal, principal_trig, false};
    if (previous != nullptr) {
      ne.angles = nearest_equivalent(sp.q, principal, principal_trig, euler, previous->euler, ne.trig);
    }
  }
  const EulerAngles& e = ne.angles;
  sp.euler = e.angles;
  // Euler rates from omega through the inverse Euler-rate Jacobian (damped near gimbal lock):
  // the one velocity feed-forward of an Euler stream.
  Eigen::Vector3d rates;
  const bool damped = euler_rates(sp.euler, ne.trig, euler, sp.omega, rates);
  sp.euler_vel = rates;
  // With a shared convention the joints' flag below is the same test on an equivalent middle angle.
  sp.gimbal_lock = e.gimbal_lock || (!shared && near_gimbal_lock(e.angles[1], euler));
  if (joints != nullptr) {
    JointSolution j;
    if (both) {
      Eigen::Vector3d joint_rates = rates;
      if (damped) {
        (void)euler_rates(nj.angles.angles, nj.trig, euler, sp.omega, joint_rates);
      } else if (nj.second != ne.second) {
        joint_rates[1] = -joint_rates[1];
      }
      j = joints->from_chain(nj.angles, nj.trig, joint_rates, damped, true);
    } else {
      j = shared ? joints->solve(sp.q, principal, principal_trig, sp.omega, prev) : joints->solve(sp.q, sp.omega, prev);
    }
    sp.joint_count = static_cast<std::uint8_t>(n);
    // All of j's entries (a fixed count, so no copy loop of n): beyond n they are 0, as sp's.
    for (std::size_t i = 0; i < j.pos.size(); ++i) {
      sp.joint_pos[i] = j.pos[i];
      sp.joint_vel[i] = j.vel[i];
    }
    sp.gimbal_lock = sp.gimbal_lock || j.gimbal_lock;
  }
  return sp;
}

Setpoint SampleCursor::next() noexcept {
  const Setpoint sp = sampler_->tick(next_, previous());
  if (next_ < sampler_->tick_count()) ++next_;
  previous_ = sp;
  started_ = true;
  return sp;
}

Setpoint SampleCursor::at(double t) noexcept {
  const Setpoint sp = sampler_->at(t, previous());
  previous_ = sp;
  started_ = true;
  return sp;
}

SampleSurvey survey(const Sampler& sampler) {
  SampleSurvey r;
  r.duration = sampler.trajectory().duration();
  r.ticks = sampler.tick_count();
  r.euler_singularity = r.joint_singularity = 10.0;
  const auto& joints = sampler.joints();
  if (joints) {
    for (const JointSpec& j : joints->mount().joints) {
      JointSurvey js;
      js.name = j.name;
      js.limit_min = j.min;
      js.limit_max = j.max;
      js.limit_vel = j.max_velocity;
      js.min_pos = 1e300;
      js.max_pos = -1e300;
      r.joints.push_back(js);
    }
  }
  SampleCursor cursor(sampler);
  for (std::size_t k = 0; k < r.ticks; ++k) {
    const bool first = cursor.previous() == nullptr;
    const std::array<double, kMaxAxes> prev_joints =
        first ? std::array<double, kMaxAxes>{} : cursor.previous()->joint_pos;
    const Setpoint sp = cursor.next();
    const double t = sp.t;
    bool finite = std::isfinite(t) && sp.q.coeffs().allFinite() && sp.omega.allFinite() && sp.alpha.allFinite() &&
                  sp.euler.allFinite();
    for (std::size_t i = 0; i < sp.joint_count; ++i) {
      finite = finite && std::isfinite(sp.joint_pos[i]) && std::isfinite(sp.joint_vel[i]);
    }
    if (!finite) {
      if (r.non_finite_ticks == 0) r.first_non_finite_t = sampler.tick_time(k);
      ++r.non_finite_ticks;
    }
    if (k == 0) r.omega_start = sp.omega.norm();
    if (k + 1 == r.ticks) r.omega_end = sp.omega.norm();
    if (const double w = sp.omega.norm(); w > r.peak_omega) {
      r.peak_omega = w;
      r.t_peak_omega = t;
    }
    if (const double a = sp.alpha.norm(); a > r.peak_alpha) {
      r.peak_alpha = a;
      r.t_peak_alpha = t;
    }
    if (const double j = sp.jerk.norm(); j > r.peak_jerk) {
      r.peak_jerk = j;
      r.t_peak_jerk = t;
    }
    if (const double s = singularity_distance(sp.euler[1], sampler.options().euler); s < r.euler_singularity) {
      r.euler_singularity = s;
      r.t_euler_singularity = t;
    }
    if (sp.gimbal_lock) {
      if (r.gimbal_lock_ticks == 0) r.first_gimbal_lock_t = t;
      ++r.gimbal_lock_ticks;
    }
    if (joints) {
      const JointSolution sol = joints->solve(sp.q, sp.omega, first ? nullptr : prev_joints.data());
      if (const double d = std::asin(std::min(1.0, sol.singularity)); d < r.joint_singularity) {
        r.joint_singularity = d;
        r.t_joint_singularity = t;
      }
      if (sol.residual > r.max_residual) {
        r.max_residual = sol.residual;
        r.t_max_residual = t;
      }
      for (std::size_t i = 0; i < r.joints.size(); ++i) {
        JointSurvey& js = r.joints[i];
        const double p = sp.joint_pos[i];
        if (p < js.min_pos) {
          js.min_pos = p;
          js.t_min = t;
        }
        if (p > js.max_pos) {
          js.max_pos = p;
          js.t_max = t;
        }
        if (std::abs(sp.joint_vel[i]) > js.peak_command_vel) {
          js.peak_command_vel = std::abs(sp.joint_vel[i]);
          js.t_peak_command_vel = t;
        }
        if (!sol.gimbal_lock && std::abs(sp.joint_vel[i]) > js.peak_vel) {
          js.peak_vel = std::abs(sp.joint_vel[i]);
          js.t_peak_vel = t;
        }
      }
    }
  }
  return r;
}

void validate_joints(const SampleSurvey& s) {
  const auto num = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return std::string(buf);
  };
  if (s.non_finite_ticks > 0) {
    throw PlanError("the plan has a NaN or infinite figure at " + std::to_string(s.non_finite_ticks) +
                    " ticks, first at t = " + num(s.first_non_finite_t) + " s: refused");
  }
  for (const JointSurvey& j : s.joints) {
    if (!(j.peak_command_vel <= bounds::kMaxJointVelocity)) {
      throw PlanError("joint '" + j.name + "' would be commanded " + num(j.peak_command_vel) + " rad/s at t = " +
                      num(j.t_peak_command_vel) + " s, above the bound " + num(bounds::kMaxJointVelocity) +
                      " rad/s (README \"Bounds\"); give the motion more time or keep it away from gimbal lock");
    }
    if (j.min_pos < j.limit_min) {
      throw PlanError("joint '" + j.name + "' would leave its limits: position " + num(j.min_pos) +
                      " rad at t = " + num(j.t_min) + " s is below min " + num(j.limit_min) + " rad");
    }
    if (j.max_pos > j.limit_max) {
      throw PlanError("joint '" + j.name + "' would leave its limits: position " + num(j.max_pos) +
                      " rad at t = " + num(j.t_max) + " s is above max " + num(j.limit_max) + " rad");
    }
    if (j.limit_vel > 0.0 && j.peak_vel > j.limit_vel) {
      throw PlanError("joint '" + j.name + "' would exceed its velocity limit: " + num(j.peak_vel) +
                      " rad/s at t = " + num(j.t_peak_vel) + " s, max_velocity " + num(j.limit_vel) + " rad/s");
    }
  }
}

void validate_joints(const Sampler& sampler) { validate_joints(survey(sampler)); }

}  // namespace rotrax
