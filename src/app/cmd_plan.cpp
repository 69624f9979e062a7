// `rotrax plan CONFIG.yaml [--rate HZ] [--at TIMES_FILE] [--out FILE.csv] [--jerk]`: plans the job's
// trajectory and writes one CSV row per setpoint (17 significant digits). --jerk appends the
// columns jx,jy,jz (world-frame angular jerk [rad/s^3]) after all the others. Everything is
// validated before anything is written: on bad input the error comes first, the exit status is 2
// and no file is created. --out is opened (a temporary file beside it) before planning, must not
// be the job file, the --at file or a file the job reads, and is renamed into place only when every
// row is written. The fixed-rate rows are written in 1 MiB chunks (every tick was checked finite
// by validate_joints), so memory stays bounded at any tick count; the rows at --at times are built
// whole and checked first. A failed write (a full disk, standard output on /dev/full) is exit 1
// naming the output.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "job_files.hpp"
#include "output_file.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/control/sampler.hpp"
#include "rotrax/io/input.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/plan/plan.hpp"
#include "text_io.hpp"

namespace rotrax::app {
namespace {

struct PlanOptions {
  std::string config;
  std::optional<double> rate;
  std::string at;
  std::string out;
  bool jerk = false;
};

std::vector<double> read_times(const std::string& path, double duration) {
  io::Input file(path, io::kDataFileCap, "the --at file");
  RowReader rows(file);
  std::vector<double> times;
  while (rows.next()) {
    if (rows.size() != 1) rows.fail(1, "expected one time per line, got " + std::to_string(rows.size()) + " values");
    const double t = rows.number(0);
    if (t < 0.0 || t > duration) {
      rows.fail(0, "time " + format_double(t) + " s is outside the trajectory [0, " + format_double(duration) + "] s");
    }
    times.push_back(t);
  }
  if (times.empty()) throw std::runtime_error(file.name() + ": no times in the file");
  return times;
}

std::string header(const Sampler& s, bool jerk) {
  std::string h = "t,qw,qx,qy,qz,wx,wy,wz,ax,ay,az,e1,e2,e3,gimbal_lock";
  if (s.joints()) {
    for (const JointSpec& j : s.joints()->mount().joints) h += "," + j.name + "_pos," + j.name + "_vel";
  }
  if (jerk) h += ",jx,jy,jz";
  return h + "\n";
}

// Appends the row; false (and nothing appended) when a figure is NaN or infinite.
bool append_row(std::string& out, const Setpoint& sp, bool jerk) {
  double v[18 + 2 * kMaxAxes];
  std::size_t n = 0;
  v[n++] = sp.t;
  v[n++] = sp.q.w();
  v[n++] = sp.q.x();
  v[n++] = sp.q.y();
  v[n++] = sp.q.z();
  for (int i = 0; i < 3; ++i) v[n++] = sp.omega[i];
  for (int i = 0; i < 3; ++i) v[n++] = sp.alpha[i];
  for (int i = 0; i < 3; ++i) v[n++] = sp.euler[i];
  v[n++] = sp.gimbal_lock ? 1.0 : 0.0;
  for (std::size_t j = 0; j < sp.joint_count; ++j) {
    v[n++] = sp.joint_pos[j];
    v[n++] = sp.joint_vel[j];
  }
  if (jerk) {
    for (int i = 0; i < 3; ++i) v[n++] = sp.jerk[i];
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  out += format_row(std::span<const double>(v, n));
  out += '\n';
  return true;
}

constexpr std::size_t kChunk = 1 << 20;  // [bytes] written at a time

int run_plan(const PlanOptions& opt) {
  std::optional<OutputFile> out;
  try {
    const JobConfig job = load_job(opt.config);
    std::vector<NamedFile> inputs = job_inputs(job);
    inputs.push_back({"the --at file", opt.at});
    check_distinct(inputs, {{"--out", opt.out}});
    out.emplace(opt.out.empty() ? OutputFile::standard_output() : OutputFile(opt.out, "--out"));
    const Trajectory tr = plan(job.plan);
    SamplerOptions so;
    so.rate_hz = opt.rate.value_or(job.rate_hz);
    if (!(so.rate_hz >= bounds::kMinRateHz && so.rate_hz <= bounds::kMaxRateHz)) {
      throw std::runtime_error("--rate: expected a rate in [" + format_double(bounds::kMinRateHz) + ", " +
                               format_double(bounds::kMaxRateHz) + "] Hz (README \"Bounds\"), got " +
                               format_double(so.rate_hz));
    }
    so.euler = job.euler;
    so.mount = job.mount;
    const Sampler sampler(tr, so);
    validate_joints(sampler);

    std::string text = header(sampler, opt.jerk);
    Setpoint prev;
    if (!opt.at.empty()) {
      const std::vector<double> times = read_times(opt.at, tr.duration());
      for (std::size_t k = 0; k < times.size(); ++k) {
        prev = sampler.at(times[k], k == 0 ? nullptr : &prev);
        if (!append_row(text, prev, opt.jerk)) {
          throw std::runtime_error(opt.at + ": the setpoint at t = " + format_double(times[k]) +
                                   " s has a NaN or infinite figure: refused");
        }
      }
    } else {
      for (std::size_t k = 0; k < sampler.tick_count(); ++k) {
        prev = sampler.tick(k, k == 0 ? nullptr : &prev);
        if (!append_row(text, prev, opt.jerk)) {
          // validate_joints checked every tick finite: this is a backstop, never a silent row.
          throw std::runtime_error("the setpoint at t = " + format_double(prev.t) + " s has a NaN or infinite figure");
        }
        if (text.size() >= kChunk) {
          out->write(text);
          text.clear();
        }
      }
    }
    out->write(text);
    out->commit();
    return 0;
  } catch (const OutputWriteError& e) {  // a failed write of rows already checked
    std::cerr << "rotrax plan: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "rotrax plan: " << e.what() << '\n';
    return 2;
  }
}

}  // namespace

void add_plan_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a job's trajectory and write its setpoints as CSV");
  cmd->add_option("config", opt->config, "job file (YAML)")->required();
  cmd->add_option("--rate", opt->rate, "sampling rate [Hz] (default: trajectory.rate_hz)");
  cmd->add_option("--at", opt->at, "sample at the times in this file (one per line, [s]) instead of the fixed rate");
  cmd->add_option("--out", opt->out, "write the CSV here instead of stdout");
  cmd->add_flag("--jerk", opt->jerk, "append the columns jx,jy,jz (world-frame angular jerk [rad/s^3], method c2)");
  cmd->callback([opt, &exit_code] { exit_code = run_plan(*opt); });
}

}  // namespace rotrax::app
