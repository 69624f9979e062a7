// One job file (YAML) loaded and validated: what to plan, how to map it to joints, how to run
// the loop and which backend to drive. Loading validates everything; nothing is enabled on error.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotrax/control/controller_config.hpp"
#include "rotrax/control/mount.hpp"
#include "rotrax/hal/backend.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/plan/plan.hpp"
#include "rotrax/stream/online_config.hpp"

namespace rotrax {

// A bad config: the message starts with "file:line:column: " and says what was expected.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file named by the job, with the key that named it ("the job file", "trajectory.waypoints_file").
struct JobFile {
  std::string role;
  std::filesystem::path path;
};

struct JobConfig {
  std::filesystem::path path;
  // Every file loading read (the job file first), and every file the job itself names as an
  // output (backend.log): the CLI refuses an output that is one of these.
  std::vector<JobFile> inputs;
  std::vector<JobFile> outputs;

  // trajectory:
  PlanRequest plan;
  double rate_hz = 1000.0;  // [Hz]
  EulerConvention euler{};  // default ZYX (rotating)

  // mount: (optional)
  std::optional<Mount> mount;

  // controller: (optional; defaults in ControllerConfig)
  ControllerConfig controller;

  // online: (optional) what a target stream may do; absent: `run --targets` is refused
  std::optional<stream::OnlineConfig> online;

  // backend:
  std::string backend_type = "sim";
  hal::CommandKind stream = hal::CommandKind::joints;  // joints with a mount, else euler
  // Builds the configured backend (parsed and validated already at load time).
  std::function<std::unique_ptr<hal::Backend>()> make_backend;
};

// What a caller replaces in the file while it is loaded (validated the same way).
struct JobOverrides {
  std::string can_log;  // a CAN backend's `log:` (candump file), e.g. rotrax run --can-log; "" = the file's
};

// Throws ConfigError.
[[nodiscard]] JobConfig load_job(const std::filesystem::path& path, const JobOverrides& overrides = {});
// A job file already in memory (the fuzz target; tests). `path` names it in messages and is the
// folder relative waypoint files are resolved against. Throws ConfigError.
[[nodiscard]] JobConfig load_job_text(const std::string& text, const std::filesystem::path& path,
                                      const JobOverrides& overrides = {});

// The file of a `plan,FILE` line of the target stream (issue 14): a YAML mapping with one key,
// `trajectory:`, written like a job's (waypoints, method, ends, limits; relative waypoint files
// resolve against the file's folder). It runs at the job's rate and in its Euler convention, and
// is timed for the job's mount: a `rate_hz` or `euler` that differs from the job's is refused.
// Throws ConfigError.
[[nodiscard]] PlanRequest load_plan_file(const std::filesystem::path& path, const JobConfig& job);

// The streamed axes: the mount's joint names for CommandKind::joints, else "e1", "e2", "e3".
[[nodiscard]] std::vector<std::string> streamed_axis_names(const JobConfig& job);

}  // namespace rotrax
