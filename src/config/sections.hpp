// The `trajectory:` and `mount:` sections of a job file. Private to rotrax::config.
#pragma once

#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "rotrax/config/job.hpp"

namespace rotrax::config {

// Fills job.plan, job.rate_hz and job.euler from the `trajectory:` node. Relative file paths
// resolve against the folder of `config_file`. Throws ConfigError.
void parse_trajectory(const YAML::Node& node, const std::string& file, const std::filesystem::path& config_file,
                      JobConfig& job);

// The `mount:` node as a Mount (2 or 3 joints). Throws ConfigError.
[[nodiscard]] Mount parse_mount(const YAML::Node& node, const std::string& file);

// The `online:` node (what a target stream may do). Throws ConfigError.
[[nodiscard]] stream::OnlineConfig parse_online(const YAML::Node& node, const std::string& file);

}  // namespace rotrax::config
