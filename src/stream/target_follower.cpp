// Following orientation targets and plans with the online generator (rotrax/stream/target_follower.hpp).
#include "rotrax/stream/target_follower.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <stdexcept>

#include "rotrax/math/euler.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/plan/c2_jerk_enclosure.hpp"

namespace rotrax::stream {

namespace {

online::Limits limits_of(const OnlineConfig& c) {
  return online::Limits{c.max_angular_velocity, c.max_angular_acceleration, c.max_angular_jerk};
}

// The limits a target is followed within while the rate of plan time changes.
online::Limits reserved_limits(const online::Limits& l) noexcept {
  return {l.max_velocity, l.max_acceleration * TargetFollower::kChangeShare, l.max_jerk * TargetFollower::kChangeShare};
}

// The generator stored a new trajectory (ok, recovering, target_clamped).
bool stored(online::Result r) noexcept {
  return r != online::Result::invalid_input && r != online::Result::uncertified;
}

// Within the reserved limits themselves: `recovering` (a start outside them) may exceed them, and
// the change is then planned again on that piece's own bounds (the loop's replan on `replanned`).
bool within_reserve(online::Result r) noexcept {
  return r == online::Result::ok || r == online::Result::target_clamped;
}

}  // namespace

TargetFollower::TargetFollower(const OnlineConfig& config, const SamplerOptions& options,
                               const Eigen::Quaterniond& start, const PlanStore* plans)
    : config_(config),
      options_(options),
      pieces_{online::Generator(limits_of(config)), online::Generator(reserved_limits(limits_of(config)))},
      tail_(limits_of(config)),
      plans_(plans) {
  if (options_.mount) joints_.emplace(*options_.mount);
  State rest;
  rest.q = start.normalized();
  (void)pieces_[0].update(rest, online::Target{rest.q, Eigen::Vector3d::Zero()});
  // The interval series the stop's enclosures use are built on their first use: here, not in the
  // loop (jerk_stop, follower_jerk_stop.cpp).
  (void)enclose_chart_jerk(rest.q, Eigen::Matrix3d::Identity(), {}, 0.0, 0.0);
}

TargetFollower::TargetFollower(const OnlineConfig& config, const SamplerOptions& options, Sampler initial,
                               const PlanStore* plans)
    : TargetFollower(config, options, initial.trajectory().at(0.0).q, plans) {
  initial_.emplace(std::move(initial));
  // The job's plan starts the run as planned (no approach: the loop starts at its first state).
  const Trajectory& tr = initial_->sampler().trajectory();
  const State end = tr.at(tr.duration());
  if (!stored(tail_.update(end, online::Target{end.q, Eigen::Vector3d::Zero()}))) {
    throw std::invalid_argument(
        "online: the plan ends moving and no stop within the online: limits could be certified");
  }
  plan_ = &*initial_;
  plan_start_ = 0.0;
  plan_end_ = tr.duration();
}

double TargetFollower::duration() const noexcept { return bounds::kMaxDuration; }

State TargetFollower::state(double t) const noexcept {
  if (plan_ == nullptr || t < plan_start_) return generator().at(t - origin_);
  if (t < plan_end_) return plan_->sampler().trajectory().at(t - plan_start_);
  return tail_.at(t - plan_end_);
}

Setpoint TargetFollower::at(double t, const Setpoint* previous) const noexcept {
  return to_setpoint(t, state(t), options_.euler, joints_ ? &*joints_ : nullptr, previous);
}

namespace {

// A generator piece's bounds over [t0, t1] of its own time (Generator::bounds: the certificate's
// proofs on the pieces of its motion that meet the window, and the target's own motion after it).
RateBounds piece_bounds(const online::Generator& g, double t0, double t1) noexcept {
  const online::Generator::Certificate c = g.bounds(t0, t1);
  return {c.omega, c.alpha, c.jerk};
}

}  // namespace

bool TargetFollower::rate_bounds(double t0, double t1, RateBounds& out) const noexcept {
  if (plan_ == nullptr) {
    out = piece_bounds(generator(), t0 - origin_, t1 - origin_);
    return true;
  }
  // The approach [origin_, plan_start_), the plan [plan_start_, plan_end_), the tail after it.
  out = {};
  const auto add = [&out](const RateBounds& b) {
    out.omega = std::max(out.omega, b.omega);
    out.alpha = std::max(out.alpha, b.alpha);
    out.jerk = std::max(out.jerk, b.jerk);
  };
  if (t0 < plan_start_) add(piece_bounds(generator(), t0 - origin_, std::min(t1, plan_start_) - origin_));
  if (t1 >= plan_start_ && t0 < plan_end_) {
    RateBounds p;
    if (!plan_->rate_bounds(std::max(t0, plan_start_) - plan_start_, std::min(t1, plan_end_) - plan_start_, p)) {
      return false;
    }
    add(p);
  }
  if (t1 >= plan_end_) add(piece_bounds(tail_, std::max(t0, plan_end_) - plan_end_, t1 - plan_end_));
  return true;
}

bool TargetFollower::replan_envelope(RateBounds& out) const noexcept {
  const online::Limits& l = pieces_[1].limits();
  out = {l.max_velocity, l.max_acceleration, l.max_jerk};
  return true;
}

double TargetFollower::next_piece(double t) const noexcept {
  constexpr double kNone = std::numeric_limits<double>::infinity();
  if (plan_ == nullptr) return t < origin_ + generator().duration() ? origin_ + generator().duration() : kNone;
  for (const double end : {plan_start_, plan_end_, plan_end_ + tail_.duration()}) {
    if (t < end) return end;
  }
  return kNone;
}

bool TargetFollower::finished(double tau) const noexcept {
  if (plan_ == nullptr) return tau - origin_ >= generator().duration();
  return tau >= plan_end_ + tail_.duration();
}

// A joint chain's forward map (the inverse of JointMapping::solve): angle = (joint - offset) / sign
// per joint, the orientation from_euler of the angles in the chain's convention; a 2-joint mount's
// third angle is 0 (the rotation it drops).
bool TargetFollower::within_limits(Eigen::Quaterniond& q, const Setpoint& due) noexcept {
  if (!joints_) return true;
  const std::size_t n = joints_->size();
  const double* prev = due.joint_count == n ? due.joint_pos.data() : nullptr;
  const JointSolution sol = joints_->solve(q, Eigen::Vector3d::Zero(), prev);
  const Mount& m = joints_->mount();
  bool inside = true;
  Eigen::Vector3d angles = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const JointSpec& j = m.joints[i];
    const double clamped = std::clamp(sol.pos[i], j.min, j.max);
    inside = inside && clamped == sol.pos[i];
    angles[static_cast<Eigen::Index>(i)] = (clamped - j.offset) / j.sign;
  }
  if (inside) return true;
  if (config_.out_of_limits == OutOfLimits::refuse) {
    ++counts_.refused_limits;
    return false;
  }
  q = from_euler(angles, joints_->chain());
  ++counts_.clamped;
  return true;
}

bool TargetFollower::follow(const TargetLine& line, const Setpoint& due) noexcept {
  online::Target goal{line.q, line.omega};
  if (!within_limits(goal.q, due)) return false;
  // The plan-time state in force: the current piece at the plan time of the command due.
  const State current = state(due.t);
  const auto t0 = std::chrono::steady_clock::now();
  // While the rate changes, within the reserved limits (piece [1]), else the online ones ([0]); an
  // update that fails keeps that piece's previous trajectory, and the piece in force stays.
  const int k = changing_ ? 1 : 0;
  const online::Result r = pieces_[k].update(current, goal);
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  counts_.peak_replan_ns = std::max<std::int64_t>(counts_.peak_replan_ns, ns);
  if (r == online::Result::invalid_input) {
    ++counts_.failed;
    return false;
  }
  if (r == online::Result::uncertified) {
    // The generator kept the previous trajectory, whose time origin stays: the motion goes on
    // unchanged toward the previous target, and the next target is tried afresh.
    ++counts_.uncertified;
    return false;
  }
  if (changing_ && !within_reserve(r)) ++counts_.beyond_reserve;
  active_ = k;
  origin_ = due.t;
  plan_ = nullptr;
  ++counts_.replans;
  return true;
}

bool TargetFollower::splice(const SamplerSource& plan, double tau) noexcept {
  const Trajectory& tr = plan.sampler().trajectory();
  // The way to rest after the plan's end first: nothing is replaced unless both pieces are certified.
  // While the rate changes, both within the reserved limits, and the plan's own bounds too.
  const int k = changing_ ? 1 : 0;
  online::Generator tail(pieces_[k].limits());
  const State end = tr.at(tr.duration());
  const State first = tr.at(0.0);
  online::Generator approach = pieces_[k];
  const State current = state(tau);
  const auto t0 = std::chrono::steady_clock::now();
  const online::Result ra = approach.update(current, online::Target{first.q, first.omega});
  const online::Result rt = tail.update(end, online::Target{end.q, Eigen::Vector3d::Zero()});
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
  counts_.peak_replan_ns = std::max<std::int64_t>(counts_.peak_replan_ns, ns);
  if (!stored(ra) || !stored(rt)) {
    ++counts_.plans_refused;
    return false;
  }
  if (changing_) {
    RateBounds own, reserve;
    (void)replan_envelope(reserve);
    const bool within = within_reserve(ra) && within_reserve(rt) && plan.rate_bounds(0.0, tr.duration(), own) &&
                        own.omega <= reserve.omega && own.alpha <= reserve.alpha && own.jerk <= reserve.jerk;
    if (!within) ++counts_.beyond_reserve;
  }
  pieces_[k] = approach;
  active_ = k;
  tail_ = tail;
  origin_ = tau;
  plan_ = &plan;
  plan_start_ = tau + generator().duration();
  plan_end_ = plan_start_ + tr.duration();
  ++counts_.plans;
  ++counts_.replans;
  return true;
}

bool TargetFollower::target(const TargetLine& line, double /*time*/, const Setpoint& due) noexcept {
  if (line.kind == LineKind::orientation) return follow(line, due);
  if (line.kind != LineKind::plan) return false;
  const SamplerSource* plan = plans_ != nullptr ? plans_->get(line.plan_slot) : nullptr;
  if (plan == nullptr || !config_.allow_plan) {
    ++counts_.plans_refused;
    return false;
  }
  return splice(*plan, due.t);
}

}  // namespace rotrax::stream
