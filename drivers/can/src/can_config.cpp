// The CAN config on its own: joint angle <-> drive counts (JointScale) and can::validate, the one
// validation of a CanConfig (the constructor and the config loader both call it).
#include "rotrax/can/can_backend.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <string>
#include <utility>

#include "can_backend_detail.hpp"
#include "rotrax/can/canopen.hpp"

namespace rotrax::can {

namespace {
using namespace canopen;
using detail::fmt;
using detail::to_ns;

std::int32_t saturate(double v) noexcept {
  if (!(v >= -2147483648.0)) return std::numeric_limits<std::int32_t>::min();  // NaN too
  if (v > 2147483647.0) return std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(v);
}
}  // namespace

std::int32_t JointScale::to_counts(double angle) const noexcept {
  return saturate(std::round(sign * (angle - offset) * counts_per_rad()));
}
bool JointScale::try_counts(double angle, std::int32_t& out) const noexcept {
  const double c = std::round(sign * (angle - offset) * counts_per_rad());
  if (!(c >= -2147483648.0 && c <= 2147483647.0)) return false;  // NaN too
  out = static_cast<std::int32_t>(c);
  return true;
}
bool JointScale::try_counts_per_s(double rate, std::int32_t& out) const noexcept {
  const double c = std::round(sign * rate * counts_per_rad());
  if (!(c >= -2147483648.0 && c <= 2147483647.0)) return false;
  out = static_cast<std::int32_t>(c);
  return true;
}
double JointScale::to_angle(std::int32_t counts) const noexcept { return offset + sign * counts / counts_per_rad(); }
std::int32_t JointScale::to_counts_per_s(double rate) const noexcept {
  return saturate(std::round(sign * rate * counts_per_rad()));
}
double JointScale::to_rate(std::int32_t counts_per_s) const noexcept { return sign * counts_per_s / counts_per_rad(); }

CanConfigError::CanConfigError(std::string key, const std::string& what, std::string expected)
    : CanError(what), key_(std::move(key)), expected_(std::move(expected)) {}

void validate(const CanConfig& c) {
  // `key`: the value's path below `backend` in a job file; `expected`: the loader's text for it
  // (defaults to `what`).
  auto fail = [](const std::string& key, const std::string& what, const std::string& expected = {}) {
    throw CanConfigError(key, "CAN backend: " + what, expected.empty() ? what : expected);
  };
  if (c.interface.empty()) fail("interface", "interface: empty name");
  if (c.joints.empty())
    fail("joints", "joints: none configured", "expected 1 to " + std::to_string(kMaxAxes) + " joints");
  if (c.joints.size() > kMaxAxes) {
    fail("joints", "joints: " + std::to_string(c.joints.size()) + " > " + std::to_string(kMaxAxes),
         "expected 1 to " + std::to_string(kMaxAxes) + " joints");
  }
  if (!(c.bitrate > 0.0)) fail("bitrate", "bitrate must be > 0 [bit/s]");
  if (!(c.bus_load_ceiling > 0.0 && c.bus_load_ceiling <= 1.0)) {
    fail("bus_load_ceiling", "bus_load_ceiling must be in (0, 1]", "expected a fraction in (0, 1], e.g. 0.7");
  }
  if (!(c.send_budget >= 0.0 && c.send_budget < 1.0)) {
    fail("send_budget", "send_budget must be in [0, 1) of the period", "expected a fraction of the period in [0, 1)");
  }
  if (c.max_dropped_cycles < 1) fail("max_dropped_cycles", "max_dropped_cycles must be >= 1");
  std::set<std::string> names;
  std::set<int> nodes;
  for (std::size_t i = 0; i < c.joints.size(); ++i) {
    const CanJoint& j = c.joints[i];
    const std::string key = "joints[" + std::to_string(i) + "].";
    const std::string at = "joint '" + j.name + "': ";
    if (!names.insert(j.name).second) fail(key + "name", at + "listed twice", "joint named twice");
    if (!(j.scale.counts_per_rev > 0.0) || !std::isfinite(j.scale.counts_per_rev)) {
      fail(key + "counts_per_rev", at + "counts_per_rev must be > 0");
    }
    if (!(j.scale.gear_ratio > 0.0) || !std::isfinite(j.scale.gear_ratio))
      fail(key + "gear_ratio", at + "gear_ratio must be > 0");
    if (j.scale.sign != 1.0 && j.scale.sign != -1.0) {
      fail(key + "sign", at + "sign must be +1 or -1", "expected 1 or -1, got " + fmt("%g", j.scale.sign));
    }
    if (!std::isfinite(j.scale.offset)) fail(key + "offset", at + "offset must be finite");
    if (j.min_angle.has_value() != j.max_angle.has_value())
      fail(key + "limits", at + "give both min and max limits, or neither");
    if (j.min_angle && !(*j.min_angle < *j.max_angle)) {
      fail(key + "limits", at + "min limit must be below max", "expected [min, max] with min < max [rad]");
    }
    if (c.profile == CanProfile::cia402) {
      if (!valid_node(j.node)) {
        fail(key + "node", at + "node id " + std::to_string(j.node) + " outside 1..127",
             "expected an integer in 1..127, got " + std::to_string(j.node));
      }
      if (!nodes.insert(j.node).second) {
        fail(key + "node", at + "node id " + std::to_string(j.node) + " used by two joints",
             "node id used by two joints");
      }
    }
  }
  if (c.profile == CanProfile::cia402) {
    if (!(c.heartbeat_period_s >= 0.001 && c.heartbeat_period_s <= 65.535)) {
      fail("heartbeat_period_s", "heartbeat_period must be in [0.001, 65.535] s");
    }
    if (!(c.heartbeat_timeout_s > c.heartbeat_period_s)) {
      fail("heartbeat_timeout_s", "heartbeat_timeout must exceed heartbeat_period");
    }
  }
  // Each timeout becomes nanoseconds on the transport clock: bounded so that it fits int64.
  const std::pair<const char*, double> timeouts[] = {{"heartbeat_timeout_s", c.heartbeat_timeout_s},
                                                     {"sdo_timeout_s", c.sdo_timeout_s},
                                                     {"boot_timeout_s", c.boot_timeout_s},
                                                     {"enable_timeout_s", c.enable_timeout_s}};
  for (const auto& [key, t] : timeouts) {
    if (!(t > 0.0 && t <= kMaxTimeoutS)) {
      fail(key, std::string(key) + " must be in (0, " + fmt("%g", kMaxTimeoutS) + "] s, got " + fmt("%g", t));
    }
  }
  if (!(c.quick_stop_timeout_s > 0.0 && c.quick_stop_timeout_s <= 60.0)) {
    fail("quick_stop_timeout_s", "quick_stop_timeout_s must be in (0, 60] s, got " + fmt("%g", c.quick_stop_timeout_s),
         c.quick_stop_timeout_s > 60.0 ? "expected at most 60 s (the wait for the drives' quick-stop ramps), got " +
                                             fmt("%g", c.quick_stop_timeout_s)
                                       : "expected a duration in (0, 60] s, got " + fmt("%g", c.quick_stop_timeout_s));
  }
  // Targets go to the drive as int32 counts (0x607A): the configured range must fit, so that a
  // target within it never saturates. Without limits: one turn, +-pi rad around the offset.
  if (c.profile == CanProfile::cia402) {
    for (std::size_t i = 0; i < c.joints.size(); ++i) {
      const CanJoint& j = c.joints[i];
      const double lo = j.min_angle ? *j.min_angle : j.scale.offset - std::numbers::pi;
      const double hi = j.max_angle ? *j.max_angle : j.scale.offset + std::numbers::pi;
      std::int32_t a = 0, b = 0;
      if (j.scale.try_counts(lo, a) && j.scale.try_counts(hi, b)) continue;
      const double far = std::abs(lo - j.scale.offset) > std::abs(hi - j.scale.offset) ? lo : hi;
      const double counts = j.scale.sign * (far - j.scale.offset) * j.scale.counts_per_rad();
      const std::string range = j.min_angle ? "limits [" + fmt("%g", lo) + ", " + fmt("%g", hi) + "] rad"
                                            : std::string("+-pi rad around the offset (no limits given)");
      fail("joints[" + std::to_string(i) + "]" + (j.min_angle ? ".limits" : ""),
           "joint '" + j.name + "': " + range + " would be " + fmt("%.4g", counts) +
               " counts, outside the int32 range of 0x607A (-2147483648..2147483647): lower counts_per_rev or "
               "gear_ratio, or give narrower limits");
    }
  }
  if (c.profile == CanProfile::raw) {
    try {
      validate(c.raw_command);
    } catch (const std::invalid_argument& e) {
      fail("raw.command", e.what());
    }
    try {
      if (c.raw_feedback) validate(*c.raw_feedback);
    } catch (const std::invalid_argument& e) {
      fail("raw.feedback", e.what());
    }
    if (c.raw_command.count != c.joints.size()) {
      fail("raw.command.fields",
           "raw command frame has " + std::to_string(c.raw_command.count) + " fields for " +
               std::to_string(c.joints.size()) + " joints",
           "expected one field per joint (" + std::to_string(c.joints.size()) + "), got " +
               std::to_string(c.raw_command.count));
    }
    if (c.raw_feedback && c.raw_feedback->count != c.joints.size()) {
      fail("raw.feedback.fields", "raw feedback frame needs one field per joint", "expected one field per joint");
    }
  }
}

}  // namespace rotrax::can
