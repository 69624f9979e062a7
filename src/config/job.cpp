#include "rotrax/config/job.hpp"

#include <sstream>

#include "backend_registry.hpp"
#include "controller_section.hpp"
#include "sections.hpp"
#include "yaml_util.hpp"

namespace rotrax {

namespace {

JobConfig parse_job(const config::YamlFile& yaml, const std::filesystem::path& path, const JobOverrides& overrides) {
  const YAML::Node& root = yaml.root;
  const std::string& file = yaml.name;
  config::check_keys(root, file, "", {"trajectory", "mount", "backend", "controller", "online"});

  JobConfig job;
  job.path = path;
  job.inputs.push_back({"the job file", path});
  config::parse_trajectory(config::required(root, file, "", "trajectory"), file, path, job);
  if (const YAML::Node mount = root["mount"]; mount.IsDefined()) job.mount = config::parse_mount(mount, file);
  job.plan.mount = job.mount;  // the timing keeps the joints' rate limits (plan.hpp)
  job.stream = job.mount ? hal::CommandKind::joints : hal::CommandKind::euler;
  // (A missing key is an invalid node in yaml-cpp: IsDefined() first, IsMap() would throw.)
  if (const YAML::Node b = root["backend"]; b.IsDefined() && b.IsMap() && b["stream"].IsDefined()) {
    job.stream = config::parse_stream(b, file, job);
  }
  job.controller = config::parse_controller(root["controller"], file, streamed_axis_names(job));
  if (const YAML::Node online = root["online"]; online.IsDefined()) job.online = config::parse_online(online, file);

  if (const YAML::Node backend = root["backend"]; backend.IsDefined()) {
    job.make_backend = config::parse_backend(backend, file, overrides);
    job.backend_type = config::as_string(config::required(backend, file, "backend", "type"), file, "backend.type");
    if (const YAML::Node log = backend["log"]; job.backend_type == "can" && log.IsDefined() && log.IsScalar()) {
      job.outputs.push_back({"backend.log", log.Scalar()});
    }
  } else {
    YAML::Node sim;
    sim["type"] = "sim";
    job.make_backend = config::parse_backend(sim, file, overrides);
    job.backend_type = "sim";
  }
  return job;
}

}  // namespace

JobConfig load_job(const std::filesystem::path& path, const JobOverrides& overrides) {
  return parse_job(config::load_yaml_file(path), path, overrides);
}

PlanRequest load_plan_file(const std::filesystem::path& path, const JobConfig& job) {
  const config::YamlFile yaml = config::load_yaml_file(path);
  const std::string& file = yaml.name;
  config::check_keys(yaml.root, file, "", {"trajectory"});
  const YAML::Node node = config::required(yaml.root, file, "", "trajectory");
  JobConfig spliced;
  config::parse_trajectory(node, file, path, spliced);
  if (node.IsMap() && node["rate_hz"].IsDefined() && spliced.rate_hz != job.rate_hz) {
    config::fail(node["rate_hz"], file, "trajectory.rate_hz",
                 "a spliced plan runs at the job's rate, " + (std::ostringstream() << job.rate_hz).str() + " Hz");
  }
  if (node.IsMap() && node["euler"].IsDefined() && !(spliced.euler == job.euler)) {
    config::fail(node["euler"], file, "trajectory.euler", "a spliced plan uses the job's Euler convention");
  }
  return spliced.plan;
}

JobConfig load_job_text(const std::string& text, const std::filesystem::path& path, const JobOverrides& overrides) {
  return parse_job(config::parse_yaml_text(text, path), path, overrides);
}

}  // namespace rotrax
