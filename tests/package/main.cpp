// An outside project's whole use of rotrax: plan a quarter turn, sample it, run it on the simulated
// backend through the library runner. Built against an install (find_package) and as a
// subproject (add_subdirectory) by tests/package/check.sh; exit 0 when the run completed.
#include <cstdio>
#include <memory>

#include "backend/sim_backend.hpp"
#include "rotrax/planning.hpp"
#include "rotrax/run/runner.hpp"

int main() {
  rotrax::JobConfig job;
  job.plan.waypoints = {{0.0, Eigen::Quaterniond::Identity(), ""},
                        {1.0, Eigen::Quaterniond(Eigen::AngleAxisd(1.5707963267948966, Eigen::Vector3d::UnitZ())), ""}};
  job.rate_hz = 100.0;
  job.stream = rotrax::hal::CommandKind::euler;
  job.make_backend = [] { return std::make_unique<rotrax::sim::SimBackend>(); };
  const rotrax::Sampler sampler(rotrax::plan(job.plan),
                                {.rate_hz = job.rate_hz, .euler = rotrax::EulerConvention::ZYX});
  rotrax::SampleCursor cursor(sampler);
  rotrax::Setpoint last;
  while (!cursor.done()) last = cursor.next();
  rotrax::Runner runner(job, {.sim_time = true});
  const rotrax::RunReport report = runner.run();
  std::printf("%zu ticks, final yaw %.6f rad, run: %s\n", sampler.tick_count(), last.euler[0], report.message.c_str());
  return sampler.tick_count() == 101 && last.euler[0] > 1.5707 && report.outcome == rotrax::Outcome::completed ? 0 : 1;
}
