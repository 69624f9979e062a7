// TargetFollower::jerk_stop (rotrax/stream/target_follower.hpp): a stop with a jerk limit along the
// followed path, on the generator piece in force, planned and proved by control_detail::jerk_stop
// (rotrax/control/jerk_stop_path.hpp; the plan in src/control/sampler_jerk_stop.cpp, the proof in
// src/control/jerk_stop_proof.cpp), which need the path in pieces of plan time with the path's
// omega, alpha and jerk at each middle and certified bounds of |jerk| and |d jerk/dtau| on it.
//
// The generator's motion is smooth between its switches (online::Generator::switches: the phase
// switches of its stop, of its chart plan's three axes and of its spin-up, and its end), so the
// window of plan time is cut there first; each stretch between switches into boxes of at most
// kBox (kMaxBoxes in all: a stretch keeps one for each later stretch), each box's |jerk| and
// |d jerk/dt| from Generator::jerk_box (exact on the stop, the spin-up and the target's own
// motion, where d jerk/dt = 0; one interval enclosure on the chart plan); each box into pieces of
// at most kPart of plan time, or the window / (kMaxPieces - kMaxBoxes - stretches) where that is
// longer (a box whose jerk is 0, the target's constant rotation, is one piece: its Taylor parts
// are exact there). Plan time tau and the generator's own time differ by the piece's origin, so
// the derivatives in tau are the generator's. Point values: Generator::at at each middle, each
// covered by a relative 1e-12 of the window's bounds (Generator::bounds, and the limits) over the
// plan times' magnitude, as SamplerSource's (jerk_stop_proof.cpp).
// Bounded work, no allocation: at most Generator::kMaxSwitches + 1 stretches, kMaxBoxes
// enclosures (each a fourth-order interval jet of the chart motion, about the cost of one of
// c2's) and kMaxPieces evaluations per window (at most two windows), then the plan's own bound
// (sampler_jerk_stop.cpp). The Path is on the stack (about 37 KB, as SamplerSource's).
#include "follower_jerk_stop.hpp"

#include <algorithm>
#include <cmath>

#include "rotrax/control/jerk_stop_path.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/stream/target_follower.hpp"

namespace rotrax::stream {

namespace {

using control_detail::kMaxPieces;
using control_detail::kPart;
using control_detail::Path;
using control_detail::Piece;

constexpr int kMaxBoxes = 32;   // enclosures per window, at most
constexpr double kJump = 0.25;  // Path::jump: the chart plan's switches jump by up to 2 J
constexpr double kBox = 4e-3;   // [s] of the generator's time per box, at most (unless the budget needs more)

// A generator piece of the followed path: plan time tau is the generator's tau - origin.
struct GeneratorPath {
  const online::Generator* g;
  double origin;
};

bool build_generator_path(const void* self, double tau0, double t_end, Path& path) noexcept {
  const auto& gp = *static_cast<const GeneratorPath*>(self);
  return stream_detail::generator_path(*gp.g, gp.origin, tau0, t_end, path);
}

}  // namespace

bool stream_detail::generator_path(const online::Generator& g, double origin, double tau0, double t_end,
                                   Path& path) noexcept {
  const GeneratorPath gp{&g, origin};
  path.count = 0;
  path.end = t_end;
  path.pad = 1e-9 * (1.0 + tau0);
  path.jump = kJump;
  const double g0 = tau0 - gp.origin, g1 = t_end - gp.origin;
  if (!(g0 >= 0.0) || !(g1 > g0) || !std::isfinite(g1)) return false;
  double edge[online::Generator::kMaxSwitches + 2];
  edge[0] = g0;
  const int n = g.switches(g0, g1, edge + 1, online::Generator::kMaxSwitches);
  if (n < 0) return false;
  edge[n + 1] = g1;
  const int stretches = n + 1;
  // The magnitudes the point values' rounding is taken against.
  const online::Generator::Certificate c = g.bounds(g0, g1);
  const online::Limits& lim = g.limits();
  const double w_big = std::max(c.omega, lim.max_velocity), a_big = std::max(c.alpha, lim.max_acceleration);
  const double j_big = std::max(c.jerk, lim.max_jerk), span = std::abs(t_end) + 1.0;
  const double width = std::max(kPart, (g1 - g0) / static_cast<double>(kMaxPieces - kMaxBoxes - stretches));
  int boxes_left = kMaxBoxes;
  for (int s = 0; s < stretches; ++s) {
    const double a = edge[s], b = edge[s + 1];
    const int keep = stretches - 1 - s;
    if (boxes_left - keep < 1) return false;
    // After the generator's end (the target's own motion) one box: its jerk is 0.
    const int want =
        a >= g.duration() ? 1 : static_cast<int>(std::clamp(std::ceil((b - a) / kBox), 1.0, double(kMaxBoxes)));
    const int boxes = std::max(1, std::min(want, boxes_left - keep));
    boxes_left -= boxes;
    for (int x = 0; x < boxes; ++x) {
      const double ba = a + (b - a) * x / boxes, bb = x + 1 == boxes ? b : a + (b - a) * (x + 1) / boxes;
      double jerk = 0.0, snap = 0.0;
      if (!g.jerk_box(ba, bb, jerk, snap)) return false;
      const online::Generator::Certificate own = g.bounds(ba, bb);  // the generator's own proof
      jerk = std::min(jerk, own.jerk);
      const bool flat = jerk == 0.0 && snap == 0.0;
      const int parts = flat ? 1 : static_cast<int>(std::max(1.0, std::ceil((bb - ba) / width)));
      for (int q = 0; q < parts; ++q) {
        if (path.count == kMaxPieces) return false;
        const double qa = ba + (bb - ba) * q / parts, qb = q + 1 == parts ? bb : ba + (bb - ba) * (q + 1) / parts;
        Piece& p = path.piece[path.count++];
        p.lo = s == 0 && x == 0 && q == 0 ? tau0 : gp.origin + qa;
        p.hi = s + 1 == stretches && x + 1 == boxes && q + 1 == parts ? t_end : gp.origin + qb;
        p.m = 0.5 * (p.lo + p.hi);
        const State st = g.at(p.m - gp.origin);
        p.w = st.omega;
        p.a = st.alpha;
        p.j = st.jerk;
        p.jseg = jerk;
        p.own_alpha = own.alpha;
        p.snap = snap;
        p.ew = 1e-12 * (w_big + a_big * span);
        p.ea = 1e-12 * (a_big + j_big * span);
        p.ej = 1e-12 * (j_big + snap * span);
        if (!(p.w.allFinite() && p.a.allFinite() && p.j.allFinite())) return false;
      }
    }
  }
  return path.count > 0;
}

bool TargetFollower::jerk_stop(double tau0, double s0, double a_max, double j_max, double t_max,
                               ProfilePieces& out) const noexcept {
  // The piece in force at tau0: the target's (or a plan's approach: up to the plan's start), the
  // plan's own, or the way to rest after it.
  GeneratorPath gp{&generator(), origin_};
  double end = bounds::kMaxDuration;
  if (plan_ != nullptr) {
    if (tau0 >= plan_start_ && tau0 < plan_end_) {
      return plan_->jerk_stop(tau0 - plan_start_, s0, a_max, j_max, t_max, out);
    }
    if (tau0 < plan_start_) {
      end = plan_start_;
    } else {
      gp = GeneratorPath{&tail_, plan_end_};
    }
  }
  const State st = state(tau0);
  const double w0 = st.omega.norm();
  const double a0 = w0 > 0.0 ? st.omega.dot(st.alpha) / w0 : 0.0;
  return control_detail::jerk_stop({&gp, &build_generator_path, end}, tau0, s0, w0, a0, a_max, j_max, t_max, out);
}

}  // namespace rotrax::stream
