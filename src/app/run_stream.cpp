// The target stream as `rotrax run` wires it (run_stream.hpp).
#include "run_stream.hpp"

#include "rotrax/control/sampler.hpp"
#include "rotrax/plan/plan.hpp"
#include "text_io.hpp"

namespace rotrax::app {

namespace {

Sampler planned(const PlanRequest& request, const SamplerOptions& options) {
  Sampler s(plan(request), options);
  if (options.mount) validate_joints(s);
  return s;
}

}  // namespace

RunStream open_run_stream(const JobConfig& job, const std::string& source, bool sim_time) {
  RunStream s;
  const bool follow = job.online && job.online->follow;
  if (follow && job.online->allow_plan) {
    // Loaded on the reader's thread: the file's trajectory, at the job's rate, in its convention,
    // checked against the mount like the job's own plan.
    JobConfig reference;
    reference.rate_hz = job.rate_hz;
    reference.euler = job.euler;
    reference.mount = job.mount;
    const SamplerOptions options{job.rate_hz, job.euler, job.mount};
    s.plans = std::make_unique<stream::PlanStore>(
        [reference, options](const std::string& path) { return planned(load_plan_file(path, reference), options); });
  }
  s.reader = std::make_unique<stream::TargetReader>(source);
  s.reader->set_plans(s.plans.get());
  if (follow) {
    const SamplerOptions options{job.rate_hz, job.euler, job.mount};
    auto f = std::make_unique<stream::TargetFollower>(*job.online, options, planned(job.plan, options), s.plans.get());
    s.follower = f.get();
    s.source = std::move(f);
  }
  s.input = std::make_unique<stream::StreamInput>(*s.reader, job.controller.target_timeout, sim_time, s.follower);
  return s;
}

TargetFigures RunStream::figures() const {
  return TargetFigures{reader ? &reader->counts() : nullptr, input ? &input->counts() : nullptr,
                       follower != nullptr ? &follower->counts() : nullptr, plans ? &plans->counts() : nullptr};
}

nlohmann::json targets_json(const TargetFigures& t) {
  if (t.reader == nullptr || t.input == nullptr) return nullptr;
  const auto& rc = *t.reader;
  const auto& in = *t.input;
  nlohmann::json errors = nlohmann::json::object();
  for (std::size_t e = 1; e < rc.by_error.size(); ++e) {
    if (rc.by_error[e] > 0) errors[std::string(stream::to_string(static_cast<stream::LineError>(e)))] = rc.by_error[e];
  }
  nlohmann::json j = {{"lines", rc.lines},           {"ignored", rc.ignored},
                      {"received", in.received},     {"applied", in.applied},
                      {"rejected", rc.rejected},     {"refused", in.refused},
                      {"rejected_by_error", errors}, {"replans", 0},
                      {"peak_replan_us", 0.0},       {"sim_waits_capped", in.sim_waits_capped}};
  if (t.follow != nullptr) {
    j["replans"] = t.follow->replans;
    j["peak_replan_us"] = static_cast<double>(t.follow->peak_replan_ns) * 1e-3;
    j["refused_joint_limits"] = t.follow->refused_limits;
    j["clamped_joint_limits"] = t.follow->clamped;
    j["uncertified_replans"] = t.follow->uncertified;
    j["plans_spliced"] = t.follow->plans;
    j["plans_refused"] = t.follow->plans_refused;
    j["beyond_reserve_in_speed_change"] = t.follow->beyond_reserve;
  }
  if (t.plans != nullptr) {
    j["plans_loaded"] = t.plans->loaded;
    j["plans_failed"] = t.plans->failed;
    if (!t.plans->first_error.empty()) j["first_plan_error"] = t.plans->first_error;
  }
  if (rc.first_error_line > 0) {
    j["first_rejected"] = {{"line", rc.first_error_line},
                           {"column", rc.first_error_column + 1},
                           {"error", std::string(stream::to_string(rc.first_error))}};
  }
  if (!rc.read_error.empty()) j["read_error"] = rc.read_error;
  return j;
}

void print_targets(std::ostream& out, const TargetFigures& t) {
  if (t.reader == nullptr || t.input == nullptr) return;
  out << "  targets: received " << t.input->received << ", applied " << t.input->applied << ", rejected "
      << t.reader->rejected << " (bad lines), refused " << t.input->refused << ", replans "
      << (t.follow != nullptr ? t.follow->replans : 0);
  if (t.follow != nullptr) {
    out << ", peak replan time " << fixed(static_cast<double>(t.follow->peak_replan_ns) * 1e-3, 1) << " us";
  }
  out << "\n";
  if (t.follow != nullptr && (t.follow->plans > 0 || t.follow->plans_refused > 0)) {
    out << "  plans: spliced " << t.follow->plans << ", refused " << t.follow->plans_refused << "\n";
  }
  if (t.plans != nullptr && !t.plans->first_error.empty())
    out << "  first refused plan: " << t.plans->first_error << "\n";
  if (t.reader->first_error_line > 0) {
    out << "  first bad line: " << t.reader->first_error_line << ", column " << t.reader->first_error_column + 1 << ": "
        << stream::to_string(t.reader->first_error) << "\n";
  }
  if (!t.reader->read_error.empty()) out << "  reading the targets failed: " << t.reader->read_error << "\n";
}

}  // namespace rotrax::app
