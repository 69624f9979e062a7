// `rotrax run CONFIG.yaml [--report FILE.json] [--log FILE.csv] [--speed FACTOR] [--sim-time]
// [--targets SOURCE]`:
// loads and validates the job, plans it, checks the joints, configures the backend (exit 2 on any
// error, nothing activated), then runs the fixed-rate loop: a live progress line on a terminal, a
// few plain lines otherwise, a summary table at the end. Exit 0 completed, 1 fault / abort / stop.
// --sim-time (sim backend only): the loop runs on simulated time, each sleep jumps to its deadline
// at once, so the outcome and the figures do not depend on how busy the machine is (wake-up
// latency and compute time are then 0); the log is written between cycles, nothing is dropped.
// --targets - | udp:ADDRESS:PORT: a target stream (rotrax/stream/target_line.hpp, README "Online
// motion") read by its own thread; `speed,F` and `stop` act on the plan along its path.
// The run itself is the library's Runner (rotrax/run/runner.hpp); this file is options, output
// and the report file.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "rotrax/config/job.hpp"
#include "rotrax/control/log_ring.hpp"
#include "rotrax/control/stop_signal.hpp"
#include "rotrax/io/input.hpp"
#include "rotrax/plan/bounds.hpp"
#include "rotrax/run/runner.hpp"
#include "run_outputs.hpp"
#include "run_stream.hpp"
#include "text_io.hpp"

namespace rotrax::app {

namespace {

struct RunOptions {
  std::string config;
  std::string report;
  std::string log;
  std::string can_log;
  double speed = 1.0;
  bool sim_time = false;
  std::string targets;
};

std::string_view phase_name(LoopPhase p) {
  switch (p) {
    case LoopPhase::motion: return "motion";
    case LoopPhase::goal: return "goal";
    case LoopPhase::stop: return "stop";
  }
  return "unknown";
}

// Every cycle as one CSV row: the command due at the cycle and the feedback measured at it.
// Written from the drain thread: the first failed write is kept and reported by close().
class CsvLog {
 public:
  CsvLog(OutputFile& out, const std::vector<std::string>& axes) : out_(out) {
    line_ = "cycle,time,phase,t,qw,qx,qy,qz,euler1,euler2,euler3,omega_x,omega_y,omega_z,fresh";
    for (const auto& a : axes) line_ += ",cmd_" + a + ",pos_" + a + ",vel_" + a + ",err_" + a;
    line_ += '\n';
    put();
  }
  void write(const LogRecord& r) {
    line_.clear();
    line_ += std::to_string(r.cycle);
    line_ += ',';
    line_ += format_double(r.time);
    line_ += ',';
    line_ += phase_name(r.phase);
    const Setpoint& sp = r.setpoint;
    const double head[] = {sp.t};
    line_ += ',';
    line_ += format_row(head);
    line_ += ',';
    line_ += format_quaternion(sp.q);
    const double vec[] = {sp.euler.x(), sp.euler.y(), sp.euler.z(), sp.omega.x(), sp.omega.y(), sp.omega.z()};
    line_ += ',';
    line_ += format_row(vec);
    line_ += r.fresh ? ",1" : ",0";
    for (std::size_t i = 0; i < r.axes; ++i) {
      const double axis[] = {r.command[i], r.position[i], r.velocity[i], r.error[i]};
      line_ += ',';
      line_ += format_row(axis);
    }
    line_ += '\n';
    put();
  }
  // Throws OutputWriteError if a write failed (the output is committed by RunOutputs).
  void close() const {
    if (!error_.empty()) throw OutputWriteError(error_);
  }

 private:
  void put() {
    if (!error_.empty()) return;
    try {
      out_.write(line_);
    } catch (const OutputWriteError& e) {
      error_ = e.what();
    }
  }
  OutputFile& out_;
  std::string line_;
  std::string error_;
};

double us(std::int64_t ns) { return static_cast<double>(ns) * 1e-3; }

nlohmann::json durations(const DurationHistogram& h) {
  return {{"count", h.count()},    {"p50", us(h.percentile_ns(0.5))}, {"p99", us(h.percentile_ns(0.99))},
          {"max", us(h.max_ns())}, {"mean", h.mean_ns() * 1e-3},      {"resolution", us(h.bin_ns())}};
}

nlohmann::json report_json(const RunReport& r, const JobConfig& job, const RunOptions& opt, const TargetFigures& t) {
  nlohmann::json j;
  j["config"] = opt.config;
  j["backend"] = job.backend_type;
  j["stream"] = std::string(hal::to_string(job.stream));
  j["euler"] = job.euler.name();
  j["axes"] = r.axis_names;
  j["rate_hz"] = job.rate_hz;
  j["speed"] = opt.speed;
  j["sim_time"] = opt.sim_time;
  j["outcome"] = std::string(to_string(r.outcome));
  j["reason"] = std::string(to_string(r.reason));
  j["stop_action"] = std::string(to_string(r.action));
  j["message"] = r.message;
  j["backend_status"] = std::string(hal::to_string(r.backend_status));
  j["axis"] = r.axis >= 0 ? nlohmann::json(r.axis_names[static_cast<std::size_t>(r.axis)]) : nlohmann::json();
  j["value"] = r.value;
  j["limit"] = r.limit;
  j["stop_cycle"] = r.stop_cycle;
  j["stop_time_s"] = r.stop_time;
  j["stop_limited_axis"] = r.stop_limited_axis >= 0
                               ? nlohmann::json(r.axis_names[static_cast<std::size_t>(r.stop_limited_axis)])
                               : nlohmann::json();
  j["stop_ramp_s"] = r.stop_ramp_time;
  j["stop_coast_s"] = r.stop_coast_time;
  j["stop_minimal_s"] = r.stop_minimal_time;
  j["stop_saturated"] = r.stop_saturated;
  j["stop_certified"] = r.stop_certified;
  j["stop_left_path"] = r.stop_left_path;
  j["speed_changes"] = r.speed_changes;
  j["speed_changes_certified"] = r.speed_changes_certified;
  j["speed_replans"] = r.speed_replans;
  j["speed_replans_uncertified"] = r.speed_replans_uncertified;
  j["final_speed"] = r.final_speed;
  j["plan_time_s"] = r.plan_time;
  j["plan_duration_s"] = r.plan_duration;
  j["run_time_s"] = r.run_time;
  const auto& s = r.stats;
  nlohmann::json tracking = nlohmann::json::object();
  nlohmann::json final_state = nlohmann::json::object();
  for (std::size_t i = 0; i < r.axis_names.size(); ++i) {
    tracking[r.axis_names[i]] = {{"max_rad", s.tracking.max_abs[i]}, {"rms_rad", s.tracking.rms(i)}};
    final_state[r.axis_names[i]] = {{"command_rad", r.final_command[i]}, {"position_rad", r.final_position[i]}};
  }
  j["stats"] = {{"cycles", s.cycles},
                {"overruns", s.overruns},
                {"skipped_ticks", s.skipped_ticks},
                {"stale_feedback", s.stale_feedback},
                {"log_dropped", s.log_dropped},
                {"wake_latency_us", durations(s.wake_latency)},
                {"compute_us", durations(s.compute)},
                {"tracking_error", tracking}};
  j["final"] = final_state;
  j["realtime"] = {{"requested", job.controller.realtime.enabled},
                   {"sched_fifo", r.realtime.fifo},
                   {"memory_locked", r.realtime.locked},
                   {"cpu_pinned", r.realtime.pinned},
                   {"notices", r.realtime.notices}};
  nlohmann::json counters = nlohmann::json::object();
  for (const auto& [name, value] : r.counters) counters[name] = value;
  j["backend_counters"] = counters;
  j["targets"] = targets_json(t);
  return j;
}

std::string axis_list(const std::vector<std::string>& axes) {
  std::string s;
  for (const auto& a : axes) s += (s.empty() ? "" : ", ") + a;
  return s;
}

void print_summary(std::ostream& out, const RunReport& r, const JobConfig& job, const TargetFigures& t) {
  const auto& s = r.stats;
  out << "rotrax run: " << to_string(r.outcome) << " after " << fixed(r.run_time, 2) << " s";
  if (r.reason != StopReason::none) out << " (" << to_string(r.reason) << ")";
  out << "\n  " << r.message << "\n";
  out << "  cycles " << s.cycles << ", overruns " << s.overruns << ", skipped ticks " << s.skipped_ticks
      << ", stale feedback " << s.stale_feedback;
  if (s.log_dropped) out << ", log records dropped " << s.log_dropped;
  out << "\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-22s %9s %9s %9s\n", "", "p50", "p99", "max");
  out << line;
  std::snprintf(line, sizeof line, "  %-22s %9.1f %9.1f %9.1f\n", "wake-up latency [us]",
                us(s.wake_latency.percentile_ns(0.5)), us(s.wake_latency.percentile_ns(0.99)),
                us(s.wake_latency.max_ns()));
  out << line;
  std::snprintf(line, sizeof line, "  %-22s %9.1f %9.1f %9.1f\n", "compute time [us]", us(s.compute.percentile_ns(0.5)),
                us(s.compute.percentile_ns(0.99)), us(s.compute.max_ns()));
  out << line;
  std::snprintf(line, sizeof line, "  %-10s %16s %16s %14s %14s\n", "axis", "max error [mrad]", "rms error [mrad]",
                "command [rad]", "measured [rad]");
  out << line;
  for (std::size_t i = 0; i < r.axis_names.size(); ++i) {
    std::snprintf(line, sizeof line, "  %-10s %16.3f %16.3f %14.5f %14.5f\n", r.axis_names[i].c_str(),
                  s.tracking.max_abs[i] * 1e3, s.tracking.rms(i) * 1e3, r.final_command[i], r.final_position[i]);
    out << line;
  }
  print_targets(out, t);
  if (!r.counters.empty()) {
    out << "  backend " << job.backend_type << ":";
    const char* sep = " ";
    for (const auto& [name, value] : r.counters) {
      out << sep << name << ' ' << value;
      sep = ", ";
    }
    out << "\n";
  }
}

// Shows the run's progress: a rewritten line on a terminal, a line per quarter of the plan
// otherwise. Prints the real-time notices once, when the loop starts.
class ProgressLine {
 public:
  ProgressLine(const Runner& runner, bool tty) : runner_(runner), tty_(tty) {}
  void operator()(const RunProgress& p) {
    if (!started_) {
      started_ = true;
      for (const auto& n : runner_.realtime().notices) std::cerr << "rotrax: note: " << n << '\n';
    }
    const double pct = p.duration > 0.0 ? 100.0 * p.plan_time / p.duration : 100.0;
    const double err = p.error * 1e3;
    if (tty_) {
      std::printf("\r  %5.1f %%   t %7.3f / %.3f s   tracking error %8.3f mrad   overruns %llu ", pct, p.plan_time,
                  p.duration, err, static_cast<unsigned long long>(p.overruns));
      std::fflush(stdout);
      drawn_ = true;
    } else if (pct >= 25.0 * (quarter_ + 1) && quarter_ < 3) {
      ++quarter_;
      std::printf("  %3d %%  t %.3f s  tracking error %.3f mrad  overruns %llu\n", 25 * quarter_, p.plan_time, err,
                  static_cast<unsigned long long>(p.overruns));
      std::fflush(stdout);
    }
  }
  void finish() const {
    if (drawn_) std::printf("\r\033[K");
    std::fflush(stdout);
  }

 private:
  const Runner& runner_;
  bool tty_;
  bool started_ = false;
  bool drawn_ = false;
  int quarter_ = 0;
};

int run_job(const RunOptions& opt) {
  // Everything that can be refused is checked before the backend is activated.
  std::unique_ptr<CsvLog> csv;
  std::unique_ptr<Runner> runner;
  RunStream stream;
  RunOutputs outputs;
  RunnerOptions ro;
  ro.speed = opt.speed;
  ro.sim_time = opt.sim_time;
  ro.stop_requests = &stop_requests();
  try {
    if (!(opt.speed >= bounds::kMinSpeed && opt.speed <= bounds::kMaxSpeed)) {
      throw std::invalid_argument("--speed: expected a factor in [" + format_double(bounds::kMinSpeed) + ", " +
                                  format_double(bounds::kMaxSpeed) + "] (README \"Bounds\"), got " +
                                  format_double(opt.speed));
    }
    JobConfig job = load_job(opt.config, JobOverrides{.can_log = opt.can_log});
    Runner::validate(job, ro);
    if (!opt.can_log.empty() && job.backend_type != "can") {
      throw std::invalid_argument("--can-log: the backend of " + opt.config + " is '" + job.backend_type +
                                  "', not 'can'");
    }
    // Every output is checked and opened (to a temporary file) before the runner builds anything;
    // the CSV sink writes only while running.
    outputs = open_run_outputs(job, opt.report, opt.log, opt.can_log);
    if (!opt.targets.empty()) {
      // With online.follow the stream's targets and plans are followed (the follower is the run's
      // source, starting with the job's plan); without, the stream changes the plan's speed and stops it.
      stream = open_run_stream(job, opt.targets, opt.sim_time);
      ro.input = stream.input.get();
    }
    if (outputs.log) ro.log = [&csv](const LogRecord& r) { csv->write(r); };
    runner = stream.source ? std::make_unique<Runner>(std::move(job), std::move(stream.source), std::move(ro))
                           : std::make_unique<Runner>(std::move(job), std::move(ro));
    if (outputs.log) csv = std::make_unique<CsvLog>(*outputs.log, runner->axes());
  } catch (const std::exception& e) {
    std::cerr << "rotrax run: " << e.what() << '\n';
    return 2;
  }
  const JobConfig& job = runner->job();
  const std::vector<std::string>& axes = runner->axes();

  const bool tty = isatty(STDOUT_FILENO) == 1;
  const double duration = runner->duration();
  std::cout << "rotrax run: " << opt.config << ": ";
  if (stream.follower != nullptr) {
    std::cout << job.plan.waypoints.size() << " waypoints, then following targets (at most "
              << format_double(bounds::kMaxDuration) << " s)";
  } else {
    std::cout << job.plan.waypoints.size() << " waypoints, " << fixed(duration, 2) << " s";
  }
  std::cout << " at " << fixed(job.rate_hz, 0) << " Hz";
  if (opt.speed != 1.0) std::cout << " (speed " << format_double(opt.speed) << ")";
  if (opt.sim_time) std::cout << " on simulated time";
  std::cout << ", backend " << job.backend_type << " streaming " << hal::to_string(job.stream) << " ("
            << axis_list(axes) << ")\n";
  // The handlers are in place before "started" is printed: a signal sent on seeing it is a stop request.
  stop_requests().store(0);
  install_stop_signal_handlers();
  if (stream.reader) {
    if (stream.reader->udp()) std::cout << "  targets: listening on UDP port " << stream.reader->port() << "\n";
    stream.reader->start();
  }
  if (!tty) std::cout << "  started\n";
  std::cout.flush();

  ProgressLine line(*runner, tty);
  const RunReport report =
      runner->run([&](const RunProgress& p) { line(p); }, std::chrono::milliseconds(tty ? 100 : 20));
  line.finish();
  if (stream.reader) stream.reader->stop();
  const TargetFigures figures = stream.figures();

  int status = report.outcome == Outcome::completed ? 0 : 1;
  try {
    if (csv) {
      if (runner->log_failed()) throw std::runtime_error("writing the log " + outputs.log->describe() + " failed");
      csv->close();
    }
    print_summary(std::cout, report, job, figures);
    for (const auto& [name, value] : report.counters) {
      if (name == "can_log_write_errors" && value > 0) {
        std::filesystem::path path = opt.can_log;
        for (const JobFile& f : job.outputs) {
          if (path.empty() && f.role == "backend.log") path = f.path;
        }
        std::cerr << "rotrax run: writing the CAN log " << io::show_path(path) << " failed (" << value
                  << " failed writes): it is incomplete\n";
        status = 1;
      }
    }
    if (outputs.report) outputs.report->write(report_json(report, job, opt, figures).dump(2) + "\n");
    outputs.commit();
  } catch (const std::exception& e) {
    std::cerr << "rotrax run: " << e.what() << '\n';
    status = status == 0 ? 1 : status;
  }
  return status;
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto opt = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Run a job's plan on its backend at the control rate");
  cmd->add_option("config", opt->config, "Job file (YAML)")->required();
  cmd->add_option("--report", opt->report, "Write the outcome and statistics as JSON");
  cmd->add_option("--log", opt->log, "Write every cycle (setpoint and feedback) as CSV");
  cmd->add_option("--can-log", opt->can_log,
                  "Write every CAN frame sent and received to FILE (candump format; overrides backend.log)");
  cmd->add_option("--speed", opt->speed, "Plan time per loop time, in [0.001, 10] (default 1)");
  cmd->add_option("--targets", opt->targets,
                  "Read a target stream from - (standard input) or udp:ADDRESS:PORT (README \"Online motion\")");
  cmd->add_flag("--sim-time", opt->sim_time,
                "Run on simulated time (sim backend only): no real waiting, outcome and figures independent of "
                "the machine's load");
  cmd->callback([opt, &exit_code] { exit_code = run_job(*opt); });
}

}  // namespace rotrax::app
