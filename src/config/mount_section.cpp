// The `mount:` section: a chain of 2 or 3 rotating joint axes with limits, sign and offset.
#include <algorithm>

#include "rotrax/plan/bounds.hpp"
#include "sections.hpp"
#include "yaml_util.hpp"

namespace rotrax::config {
namespace {

Axis parse_axis(const YAML::Node& node, const std::string& file, const std::string& key) {
  const std::string a = as_string(node, file, key);
  if (a == "x" || a == "X") return Axis::X;
  if (a == "y" || a == "Y") return Axis::Y;
  if (a == "z" || a == "Z") return Axis::Z;
  fail(node, file, key, "expected x, y or z, got '" + a + "'");
}

JointSpec parse_joint(const YAML::Node& node, const std::string& file, const std::string& key) {
  check_keys(node, file, key, {"name", "axis", "min", "max", "max_velocity", "max_acceleration", "sign", "offset"});
  JointSpec j;
  j.name = required_string(node, file, key, "name");
  if (j.name.empty() || j.name.find_first_of(", \t\n\"") != std::string::npos) {
    fail(node["name"], file, key + ".name", "expected a name without commas, quotes or spaces, got '" + j.name + "'");
  }
  j.axis = parse_axis(required(node, file, key, "axis"), file, key + ".axis");
  j.min = optional_double(node, file, key, "min").value_or(j.min);
  j.max = optional_double(node, file, key, "max").value_or(j.max);
  if (!(j.min < j.max)) {
    fail(node, file, key, "expected min < max, got min " + std::to_string(j.min) + ", max " + std::to_string(j.max));
  }
  if (const auto v = optional_double(node, file, key, "max_velocity")) {
    j.max_velocity = require_positive(*v, node["max_velocity"], file, key + ".max_velocity");
  }
  if (const auto v = optional_double(node, file, key, "max_acceleration")) {
    const YAML::Node at = node["max_acceleration"];
    j.max_acceleration =
        require_within(require_positive(*v, at, file, key + ".max_acceleration"), bounds::kMinLimitAcceleration,
                       bounds::kMaxAngularAcceleration, "rad/s^2", at, file, key + ".max_acceleration");
  }
  if (const auto s = optional_double(node, file, key, "sign")) {
    if (*s != 1.0 && *s != -1.0)
      fail(node["sign"], file, key + ".sign", "expected 1 or -1, got " + node["sign"].Scalar());
    j.sign = *s;
  }
  j.offset = optional_double(node, file, key, "offset").value_or(0.0);
  return j;
}

}  // namespace

Mount parse_mount(const YAML::Node& node, const std::string& file) {
  check_keys(node, file, "mount", {"joints"});
  const YAML::Node joints = required(node, file, "mount", "joints");
  require_sequence(joints, file, "mount.joints");
  if (joints.size() != 2 && joints.size() != 3) {
    fail(joints, file, "mount.joints",
         "expected 2 joints (pan-tilt) or 3 joints, got " + std::to_string(joints.size()));
  }
  Mount m;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const std::string key = "mount.joints[" + std::to_string(i) + "]";
    JointSpec j = parse_joint(joints[i], file, key);
    if (std::any_of(m.joints.begin(), m.joints.end(), [&](const JointSpec& o) { return o.name == j.name; })) {
      fail(joints[i]["name"], file, key + ".name", "duplicate joint name '" + j.name + "'");
    }
    if (!m.joints.empty() && m.joints.back().axis == j.axis) {
      fail(joints[i]["axis"], file, key + ".axis",
           "expected an axis different from the previous joint's (two consecutive rotations about the same axis "
           "are one joint)");
    }
    m.joints.push_back(std::move(j));
  }
  return m;
}

}  // namespace rotrax::config
