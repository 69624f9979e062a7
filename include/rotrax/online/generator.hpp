// Online jerk-limited orientation generator (issue 14): from any state (q, omega, alpha) to a target
// (q, optional omega) under |omega| <= V, |alpha| <= A, |jerk| <= J (Euclidean norms, world frame).
// The math, its sources and invariants (the code in src/online/ follows it):
//
// Chart. Everything is planned in the tangent chart at the target: q(t) = q_T Exp(e(t)), e in R^3 a
// rotation vector, |e(0)| <= pi (shortest arc; q and -q are the same rotation). With the right
// Jacobian J = J_r(e) (Barfoot, "State Estimation for Robotics", 2017, sec. 7.1.5; its derivatives
// in rotrax/plan/c2_spline.hpp): body omega = J e', alpha = J e'' + J' e',
// R^T jerk_world = J e''' + 2 J' e'' + J'' e' + omega x alpha. At e = 0, J = I and J' = 0, so the
// target state is met exactly: e(T) = 0, e'(T) = R_T^T omega_T, e''(T) = 0. The start is mapped
// exactly the other way (A = J^-1): e'(0) = A omega_b, e''(0) = A (alpha_b - J' e'(0)), so the
// hand-off is exact up to rounding.
//
// Profiles. In an orthonormal frame whose first axis is e(0) (the line through the target), each
// axis is a 1-D jerk-limited profile (src/online/profile.hpp): the time-optimal velocity change
// to a cruise velocity vc (jerk, constant acceleration, jerk; a = 0 at vc), a cruise at the
// velocity limit if the distance needs it, and the velocity change from vc to the target rate.
// vc solves the distance equation by a bracketed root search (at most 100 Illinois or bisection steps per
// bracket, 12 brackets); from rest to rest this is the 7-phase "double S" profile, time-optimal.
// An axis with a non-zero target rate that finishes before the slowest axis is planned to meet
// the target point moving at that rate and follows it (at most 6 synchronisation rounds).
//
// Certification (src/online/bound.hpp), a proof, not sampling. On every interval between phase
// switches the components of e, e', e'', e''' are polynomials whose ranges are computed exactly
// (critical points); their cross products are enclosed by interval products. For theta = |e| <= pi
// the scalar functions of J_r are alternating series with decreasing terms (Leibniz), so
// 0 < a <= 1/2, 0 < b <= 1/6, |A1| <= 1/12, |B1| <= 1/60, |A2| <= 1/90, |B2| <= 1/630, and
// |omega| <= |e'|, |alpha| <= |e''| + |e x e'| |e'| (1/6 + theta/12 + theta^2/60), and a like
// bound for the jerk (every curvature term carries a cross product of e, e', e''; all vanish on a
// line through the target, where the chart and SO(3) derivatives agree exactly). If the bound
// exceeds a limit, the interval is halved (depth <= 2); if it still does, the fallback below is
// used (kAttempts = 1: lowering the chart limits does not lower the curvature terms, measured), and
// before any chart plan the bound at the start state alone is checked. A plan is only reported `ok` when its
// bound is within the limits (to 1e-10 relative, rounding of the bound itself ~1e-15).
//
// Fallback (src/online/stop.hpp), when no chart plan is certified (a start far off the line to the
// target, or |omega x alpha| large against J: at the chart origin the SO(3) jerk is
// e''' + (omega x alpha)/2, so every chart plan with |e'''| <= J truly exceeds J there): stop in
// the world frame (alpha to 0 at constant world jerk, q integrated by a sixth-order Magnus method
// to 1e-9 rad per rad swept; then a brake about a fixed axis, which may first cruise on about that
// axis to the point of its great circle nearest the goal when that is faster overall: stop.hpp,
// aim_brake), whose peaks are exact; then the chart plan from
// rest, which is on the line through the target (exact); for a moving target that plan goes to
// q_pre behind the target on its great circle and a 1-D spin-up about the target's axis ends at
// (q_T, omega_T). Every start within the limits gets a certified plan this way.
//
// Invariants: after update() returned ok or recovering, at(0) reproduces the state planned from
// (|dq| ~ 1e-16 rad, omega and alpha to rounding); at(t) for t >= duration() is the target moving
// at its omega (q_T Exp(R_T^T omega_T (t - T))). No allocation, no exception, bounded iteration
// counts in update() and at(); both are O(1) (README "Benchmarks" and /work/notes/issue-14-gen2.md
// for the measured cost).
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "rotrax/plan/trajectory.hpp"

namespace rotrax::online {

struct Limits {             // all > 0 and finite (validated by Generator's constructor: std::invalid_argument)
  double max_velocity;      // [rad/s]   |omega|
  double max_acceleration;  // [rad/s^2] |alpha|
  double max_jerk;          // [rad/s^3] |d alpha/dt|
};

struct Target {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // unit (either sign; normalised)
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();        // [rad/s] world frame, optional feed-forward
};

enum class Result : std::uint8_t {
  ok,             // trajectory within the limits (certified) reaching the target
  recovering,     // start state outside the limits (|omega| > V, |alpha| > A, or
                  // |omega + alpha |alpha| / (2 J)| > V: braking alpha would overshoot V): the
                  // trajectory first brings it back inside within max_acceleration (or the start's
                  // |alpha| if larger) and max_jerk (certified), then reaches the target
  invalid_input,  // non-finite state or target, or a zero quaternion: the previous trajectory is kept
  // Added by `online` (after the contract's three):
  target_clamped,  // |target omega| > max_velocity: it was scaled to max_velocity, otherwise as ok
  uncertified,     // neither the chart plan nor the fallback could be certified: the previous
                   // trajectory is kept (never an unproven one). Measured only for starts outside
                   // the limits whose alpha settles over more than ~100 rad of rotation (the
                   // fallback's integration is refused there; stop.hpp).
};

[[nodiscard]] const char* to_string(Result r) noexcept;

namespace detail {
// One 1-D jerk-limited profile: up to 7 constant-jerk phases, then constant velocity.
struct Profile {
  static constexpr int kMaxPhases = 7;
  std::array<double, kMaxPhases + 1> t{};            // [s] phase start times; t[n] = end of the profile
  std::array<double, kMaxPhases + 1> p{}, v{}, a{};  // state at each phase start (p, v, a)
  std::array<double, kMaxPhases> j{};                // [unit/s^3] jerk of each phase
  int n = 0;                                         // phases used
  double drift = 0.0;  // [unit/s] the profile is of p - drift t (an axis following a moving target)
  [[nodiscard]] double duration() const noexcept { return t[n]; }
};

// The fallback (src/online/stop.hpp): settle alpha to 0 at constant world jerk, then brake about
// a fixed world axis to rest (duration; 0 when the chart plan was used alone); after the chart
// plan, for a moving target, a spin-up about the target's fixed world axis (spin; n = 0 if none).
struct Stop {
  static constexpr int kMaxSteps = 256;
  Eigen::Vector3d w0 = Eigen::Vector3d::Zero();  // [rad/s] omega at the start (world)
  Eigen::Vector3d u = Eigen::Vector3d::UnitX();  // direction of alpha_0
  double a = 0.0, j = 0.0, tau = 0.0, h = 0.0;   // |alpha_0|, jerk, settle time, Magnus step [s]
  int steps = 0;
  static constexpr int kStride = 4;  // steps per stored knot (at() redoes at most kStride - 1)
  std::array<Eigen::Quaterniond, kMaxSteps / kStride + 1> knots{};  // q at i kStride h
  Eigen::Quaterniond qs = Eigen::Quaterniond::Identity();           // end of the settle
  Eigen::Vector3d n = Eigen::Vector3d::UnitX();                     // brake axis (world)
  Profile brake{};                                                  // brake angle phi(t) from 0
  double duration = 0.0;                                            // [s] tau + brake
  Eigen::Quaterniond q_pre = Eigen::Quaterniond::Identity();        // start of the spin-up (at rest)
  Eigen::Vector3d spin_axis = Eigen::Vector3d::UnitX();             // omega_T / |omega_T| (world)
  Profile spin{};                                                   // spin angle from 0, 0 -> |omega_T|
};
}  // namespace detail

// Invariant: between updates the planned trajectory is fixed; at() is a pure function of t.
class Generator {
 public:
  explicit Generator(const Limits& limits);
  // Replans from `current` (q, world omega, world alpha of rotrax::State; jerk is ignored) to `target`.
  [[nodiscard]] Result update(const State& current, const Target& target) noexcept;
  // The planned motion, t [s] from the last update; past duration() it continues at the target
  // (rest, or constant target omega). State has q, omega, alpha, jerk (world frame). Before the
  // first successful update: rest at identity.
  [[nodiscard]] State at(double t) const noexcept;
  [[nodiscard]] double duration() const noexcept;  // [s] until the target state is reached
  [[nodiscard]] const Limits& limits() const noexcept;
  // Diagnostics of the last successful update: the certified upper bounds of |omega|, |alpha|,
  // |jerk| over [0, duration()] and the number of plans tried (1 = first plan certified).
  struct Certificate {
    double omega = 0.0, alpha = 0.0, jerk = 0.0;
    int attempts = 0;
    bool stopped = false;  // the fallback was used: stop first (src/online/stop.hpp), then the chart plan
  };
  [[nodiscard]] const Certificate& certificate() const noexcept { return certificate_; }
  // Certified upper bounds of |omega|, |alpha|, |jerk| over the window [t0, t1] of the planned
  // motion (t from the last update; past duration() the target's own motion): the certificate's
  // proofs on the pieces that meet the window only (src/online/window.cpp), never above
  // certificate() within [0, duration()]. O(1), no allocation.
  [[nodiscard]] Certificate bounds(double t0, double t1) const noexcept;
  // For a stop with a jerk limit along the planned motion (stream::TargetFollower::jerk_stop): the
  // times in (t0, t1) where its jerk may jump (the settle's end and the brake's phase switches, the
  // chart plan's start and its three axes' phase switches and ends, the spin-up's, and duration()),
  // in increasing order, into out[0 .. count); the count, or -1 when there are more than max.
  // O(1), no allocation (at most kMaxSwitches).
  static constexpr int kMaxSwitches = 48;
  [[nodiscard]] int switches(double t0, double t1, double* out, int max) const noexcept;
  // Certified upper bounds of |jerk| and |d jerk/dt| (world frame) over [t0, t1], a stretch with
  // no switch inside (window.cpp): exact on the stop and the spin-up (constant world jerk, or a
  // fixed axis: d jerk/dt = 0 between switches) and after duration() (0); on the chart plan from
  // one interval enclosure of the chart motion (rotrax/plan/c2_jerk_enclosure.hpp). false: no
  // enclosure. No allocation.
  [[nodiscard]] bool jerk_box(double t0, double t1, double& jerk, double& snap) const noexcept;

 private:
  Limits limits_;
  Eigen::Quaterniond target_q_ = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d frame_ = Eigen::Matrix3d::Identity();    // columns: chart axes of the profiles
  Eigen::Vector3d target_rate_ = Eigen::Vector3d::Zero();  // e'(T) = R_T^T omega_T [rad/s]
  std::array<detail::Profile, 3> axis_{};
  // The fallback's stop before the chart plan (duration 0 if none), two buffers: update() plans
  // into the unused one and switches only on success (no copy, the previous plan kept otherwise).
  std::array<detail::Stop, 2> stops_{};
  int stop_index_ = 0;
  double duration_ = 0.0;
  double chart_duration_ = 0.0;                                  // [s] of the chart plan
  Eigen::Quaterniond chart_q_ = Eigen::Quaterniond::Identity();  // the chart's origin (target_q_ or q_pre)
  Certificate certificate_{};
};

}  // namespace rotrax::online
