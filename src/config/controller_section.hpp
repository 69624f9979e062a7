// The `controller:` section of a job file and the streamed axes it refers to. Private to rotrax::config.
#pragma once

#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "rotrax/config/job.hpp"
#include "rotrax/control/controller_config.hpp"

namespace rotrax::config {

// `axis_names`: the streamed axes, for per-axis values given as a list or a map by name.
// An undefined node gives the defaults. Throws ConfigError.
[[nodiscard]] ControllerConfig parse_controller(const YAML::Node& node, const std::string& file,
                                                const std::vector<std::string>& axis_names);

// `backend.stream`: joints (needs a mount) or euler. Throws ConfigError.
[[nodiscard]] hal::CommandKind parse_stream(const YAML::Node& backend, const std::string& file, const JobConfig& job);

}  // namespace rotrax::config
