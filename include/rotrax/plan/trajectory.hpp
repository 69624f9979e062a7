// A planned orientation trajectory: a timed quaternion spline with analytic derivatives.
// bezier: Shoemake 1985 ("Animating rotation with quaternion curves") control points a_n, b_n as in
// tests/data/README.md, each segment q_n, a_n, b_{n+1}, q_{n+1} evaluated by De Casteljau of
// shortest-path slerps; omega and alpha by forward-mode dual numbers over the same evaluation.
// slerp: piecewise slerp (C0).
// c2: cubic rotation-vector spline with continuous alpha (rotrax/plan/c2_spline.hpp).
#pragma once

#include <cstddef>
#include <vector>

#include <Eigen/Geometry>

#include "rotrax/plan/c2_spline.hpp"
#include "rotrax/plan/decasteljau.hpp"
#include "rotrax/plan/time_warp.hpp"

namespace rotrax {

// Orientation and its exact time derivatives at one instant.
struct State {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  // [rad/s] world frame (body frame on request)
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();  // [rad/s^2] world frame (body frame on request)
  // [rad/s^3] d alpha/dt in the world frame (body frame on request: the same vector in body axes).
  // c2 only: bezier and slerp leave it zero (their jerk is unbounded at waypoints).
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();
};

enum class Method { slerp, bezier, c2 };
enum class Frame { world, body };
// The bezier end control points a_0 and b_N (slerp has none):
//   lecture  a_0 = S(q_0, S(q_2, q_1, 2), 1/3), b_N likewise (the reference construction): the
//            curve starts and ends moving
//   rest     a_0 = q_0, b_N = q_N: omega = 0 at t = 0 and t = duration (start and stop at rest)
// The c2 end rates (c2_spline.hpp):
//   rest     omega = 0 and alpha = 0 at both ends (quartic end segments)
//   natural  alpha = 0 at both ends
//   scipy    end rates = the first and last chord rates rotvec / dt (scipy's RotationSpline);
//            lecture means the same for c2 (the curve starts and ends moving, as bezier's lecture)
// natural and scipy are c2 only.
enum class Ends { lecture, rest, natural, scipy };

// Invariants: knot_times()[0] == 0, strictly increasing, one more knot than segments; waypoints()
// unit and sign-aligned (q_n . q_{n+1} >= 0), so the sampled quaternion is sign continuous.
class Trajectory {
 public:
  // plan() is the usual way to build one (it validates with messages and times the segments).
  // Throws std::invalid_argument unless >= 2 waypoints with one finite, strictly increasing time
  // each; waypoints are normalized; no two consecutive ones may be 180 degrees apart (not
  // checked here). The times are shifted so the trajectory starts at 0. Repeated waypoints are holds.
  Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times);
  // The same with the given end rule (slerp ignores it; natural and scipy need c2). With 2 waypoints and rest
  // ends the bezier path is the slerp arc with the rest-to-rest timing 3u^2 - 2u^3.
  Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends);
  // c2 with a first guess of the knots' body-frame angular velocities [rad/s] (one per waypoint)
  // for its rate iteration (c2::build): the same spline to the iteration's tolerance, in fewer
  // steps when the guess is close (the planner's model of the spline, src/plan/plan.cpp).
  Trajectory(std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends,
             const std::vector<Eigen::Vector3d>& c2_rates);
  // Point-to-point slerp (issue 12): every segment rests at both its waypoints and moves along its
  // great arc with the trapezoidal speed profile that fills its duration h with the acceleration
  // max_acceleration [rad/s^2]: ramp up for v/a, cruise at v, ramp down for v/a, with
  // v = (a h - sqrt(a^2 h^2 - 4 a theta)) / 2 the least cruise speed that covers theta in h (for the
  // least h, max(theta/w + w/a, 2 sqrt(theta/a)), this is the time-optimal profile for w and a).
  // Exact peaks: |omega| <= v, |alpha| = a on the ramps and 0 elsewhere. Throws
  // std::invalid_argument unless method is slerp, a > 0 and a h^2 >= 4 theta for every segment.
  Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times,
             double max_acceleration);
  // The same with one acceleration per segment (as many as segments): the timing's scaled segments
  // (a segment's time scaled by s is duration h s and acceleration a / s^2: the same path at 1/s
  // the speed, v / s, ramps s ta).
  Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times,
             const std::vector<double>& accelerations);

  // Time-warped bezier (issue 12 item 2, rotrax/plan/time_warp.hpp): the curve of `geometry` (a
  // bezier trajectory, not itself warped), run through the time map: knot_times() become the map's
  // times at the segment boundaries, at(t) chains the map's rate into omega and alpha. Throws
  // std::invalid_argument unless the geometry is bezier and unwarped, the map has K >= 1 grid
  // intervals per segment, increasing times from 0 and rates >= 0 (positive on every interval).
  Trajectory(const Trajectory& geometry, TimeMap map);

  [[nodiscard]] double duration() const noexcept { return times_.back(); }  // [s]
  // Makes this the same path with every time multiplied by k > 0 (not warped): omega / k, alpha / k^2,
  // jerk / k^3 at the same points. For c2 this is the spline the given times times k would build
  // (its rate equations scale uniformly: every term of a row by the same power of 1/k, and the end
  // rules with them), without solving it again; point-to-point slerp's profiles scale with it.
  // Every segment ends at least k (1 + 4 eps) times as long as it was (its end nudged up by ulps),
  // so its rates fall by at least k whatever the rounding of k t.
  void scale_times(double k);
  // True for a time-warped trajectory; its map, and the geometry's nominal duration of segment n [s]
  // (for an unwarped trajectory the map is empty and the nominal duration is the segment's).
  [[nodiscard]] bool warped() const noexcept { return tmap_.per_segment > 0; }
  [[nodiscard]] const TimeMap& time_map() const noexcept { return tmap_; }
  [[nodiscard]] double nominal_duration(std::size_t n) const noexcept {
    return warped() ? nominal_[n + 1] - nominal_[n] : times_[n + 1] - times_[n];
  }
  // The geometry at its nominal parameter u in [0, 1] of segment n: derivatives per nominal second
  // (for an unwarped trajectory the same as segment_state). The certified peaks enclose this.
  [[nodiscard]] State geometry_state(std::size_t n, double u) const noexcept { return eval(n, u, Frame::world); }
  // geometry_state at u0 and u1 at once (bezier: both points in one paired De Casteljau, decasteljau.hpp).
  void geometry_states(std::size_t n, double u0, double u1, State& a, State& b) const noexcept;
  [[nodiscard]] Method method() const noexcept { return method_; }
  [[nodiscard]] Ends ends() const noexcept { return ends_; }
  // True for the point-to-point slerp constructor (rest at every waypoint, trapezoidal speed).
  [[nodiscard]] bool point_to_point() const noexcept { return !warp_.empty(); }
  // Point-to-point: the cruise speed v [rad/s] and acceleration a [rad/s^2] of segment n (exact peaks).
  [[nodiscard]] double p2p_speed(std::size_t n) const noexcept { return warp_.empty() ? 0.0 : warp_[n].v; }
  [[nodiscard]] double p2p_acceleration(std::size_t n) const noexcept { return warp_.empty() ? 0.0 : warp_[n].a; }
  [[nodiscard]] std::size_t segment_count() const noexcept { return times_.size() - 1; }
  [[nodiscard]] const std::vector<double>& knot_times() const noexcept { return times_; }  // [s]
  [[nodiscard]] const std::vector<Eigen::Quaterniond>& waypoints() const noexcept { return q_; }
  // Bezier control points of segment n: a_n (outgoing at q_n) and b_{n+1} (incoming at q_{n+1}).
  // For slerp: the points at 1/3 and 2/3 of the arc (the slerp curve's own Bezier form). Not for c2.
  [[nodiscard]] const Eigen::Quaterniond& control_a(std::size_t n) const noexcept { return seg_[n].p[1]; }
  [[nodiscard]] const Eigen::Quaterniond& control_b(std::size_t n) const noexcept { return seg_[n].p[2]; }
  // The level-1 chord v_i = log(p_i^-1 p_{i+1}) [rad/2] of segment n, i = 0..2, that evaluation uses
  // (slerp: i = 0 is log(q_n^-1 q_{n+1})). For the certified peaks (rotrax/plan/peaks.hpp).
  [[nodiscard]] const Eigen::Vector3d& segment_chord(std::size_t n, int i) const noexcept { return seg_[n].v[i]; }
  // c2 only: segment n's rotation-vector polynomial (c2_spline.hpp), for the certified peaks.
  [[nodiscard]] const c2::Segment& c2_segment(std::size_t n) const noexcept { return c2_[n]; }

  // The segment holding t: the n with knot_times()[n] <= t < knot_times()[n+1] (the last one for t >= duration).
  [[nodiscard]] std::size_t segment_at(double t) const noexcept;

  // State at time t [s], clamped to [0, duration] (outside: held orientation, zero derivatives).
  // At an interior knot the outgoing segment is used.
  [[nodiscard]] State at(double t) const noexcept { return at(t, Frame::world); }
  [[nodiscard]] State at(double t, Frame frame) const noexcept;
  // Orientation only (no derivatives), same curve as at(t).q to rounding.
  [[nodiscard]] Eigen::Quaterniond orientation(double t) const noexcept;
  // Orientation, and the full state, of segment n at its own parameter u in [0, 1] (no lookup):
  // the fraction u of the segment's time (warped: of its plan time, mapped through the time map).
  [[nodiscard]] Eigen::Quaterniond segment_orientation(std::size_t n, double u) const noexcept;
  [[nodiscard]] State segment_state(std::size_t n, double u, Frame frame = Frame::world) const noexcept {
    return warped() ? warped_state(n, times_[n] + u * (times_[n + 1] - times_[n]), frame) : eval(n, u, frame);
  }

 private:
  // The constructor with an end rule; c2_rates: c2's first guess (nullptr: none).
  Trajectory(Method method, std::vector<Eigen::Quaterniond> waypoints, std::vector<double> times, Ends ends,
             const std::vector<Eigen::Vector3d>* c2_rates);
  // bezier: one segment's control polygon (rotrax/plan/decasteljau.hpp). slerp: p[0] = q_n,
  // p[3] = q_{n+1}, the points at 1/3 and 2/3 of the arc, and v[0] = log(q_n^* q_{n+1}) the whole
  // chord (only level 1 is evaluated).
  using Segment = bezier::Polygon;
  // Point-to-point speed profile of one segment: arc angle theta [rad], ramp time ta [s], speed v, acceleration a.
  struct Warp {
    double theta = 0.0, ta = 0.0, v = 0.0, a = 0.0;
  };
  // Arc fraction x, dx/dt, d2x/dt2 at local time tau [s] of segment n (point-to-point only).
  void warp_at(std::size_t n, double tau, double& x, double& dx, double& ddx) const noexcept;
  [[nodiscard]] State eval(std::size_t n, double u, Frame frame) const noexcept;
  void build_bezier();                                       // bezier's polygons into seg_ (trajectory.cpp)
  void build_p2p(const std::vector<double>& accelerations);  // the point-to-point profiles into warp_
  // Warped: grid interval holding plan time t within segment n, and the state there.
  [[nodiscard]] std::size_t grid_at(std::size_t n, double t) const noexcept;
  [[nodiscard]] double geometry_u(std::size_t i, double t) const noexcept;
  [[nodiscard]] State warped_state(std::size_t n, double t, Frame frame) const noexcept;

  Method method_;
  Ends ends_;
  std::vector<double> times_;
  std::vector<Eigen::Quaterniond> q_;
  std::vector<Segment> seg_;
  std::vector<double> sign_;     // +-1 per segment: keeps at(t).q sign continuous across knots
  std::vector<c2::Segment> c2_;  // c2 only
  std::vector<Warp> warp_;       // point-to-point slerp only (else empty)
  TimeMap tmap_;                 // time-warped bezier only (else per_segment = 0)
  std::vector<double> nominal_;  // warped: the geometry's knot times [s] (times_ are the plan's)
};

}  // namespace rotrax
