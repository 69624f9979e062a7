// The `online:` section: the limits of the motion toward streamed targets, whether a `plan,` line
// may load a file, and what a target outside the mount's joint limits does.
//   online:
//     max_angular_velocity: 2.0       # [rad/s], required, in [1e-3, 100]
//     max_angular_acceleration: 10.0  # [rad/s^2], required, in [1e-3, 1e5]
//     max_angular_jerk: 100.0         # [rad/s^3], required, in [1e-3, 1e7]
//     follow: true                    # follow orientation targets (false: speed and stop of the plan only)
//     allow_plan: false               # may `plan,FILE.yaml` load a waypoint plan
//     out_of_limits: refuse           # refuse | clamp
#include "rotrax/plan/bounds.hpp"
#include "sections.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {

namespace {

double required_limit(const YAML::Node& node, const std::string& file, const char* key, double hi, const char* unit) {
  const std::string path = key_path("online", key);
  const YAML::Node v = required(node, file, "online", key);
  return require_within(require_positive(as_double(v, file, path), v, file, path), 1e-3, hi, unit, v, file, path);
}

}  // namespace

stream::OnlineConfig parse_online(const YAML::Node& node, const std::string& file) {
  require_map(node, file, "online");
  check_keys(node, file, "online",
             {"max_angular_velocity", "max_angular_acceleration", "max_angular_jerk", "follow", "allow_plan",
              "out_of_limits"});
  stream::OnlineConfig c;
  c.max_angular_velocity = required_limit(node, file, "max_angular_velocity", bounds::kMaxAngularVelocity, "rad/s");
  c.max_angular_acceleration =
      required_limit(node, file, "max_angular_acceleration", bounds::kMaxAngularAcceleration, "rad/s^2");
  c.max_angular_jerk = required_limit(node, file, "max_angular_jerk", 1e7, "rad/s^3");
  c.follow = optional_bool(node, file, "online", "follow").value_or(true);
  c.allow_plan = optional_bool(node, file, "online", "allow_plan").value_or(false);
  if (const auto o = optional_string(node, file, "online", "out_of_limits")) {
    if (*o == "refuse") {
      c.out_of_limits = stream::OutOfLimits::refuse;
    } else if (*o == "clamp") {
      c.out_of_limits = stream::OutOfLimits::clamp;
    } else {
      fail(node["out_of_limits"], file, "online.out_of_limits", "expected refuse or clamp, got '" + *o + "'");
    }
  }
  return c;
}

}  // namespace rotrax::config
