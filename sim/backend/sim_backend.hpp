// The simulated backend: one ServoModel per streamed axis (joints, or the three Euler angles),
// with faults injected by cycle from the config or a test. A write() at time T commands the axes
// for the coming period and steps them to T + period, T the call's hal::CycleTime: the axes first
// catch up, under the previous command, on whole periods that passed since the last write (an
// overrun; time is counted from the first read() or write() after activate(), and a caller whose
// time does not move gets exactly one period per write). The sim's cycle, which faults refer to,
// is the number of write() calls since activate().
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "backend/servo_model.hpp"
#include "rotrax/hal/backend.hpp"

namespace rotrax::sim {

enum class FaultKind : std::uint8_t {
  feedback_frozen,   // read() repeats the last measurement (same stamp): the loop sees no fresh data
  feedback_dropped,  // read() returns no_data
  feedback_delayed,  // read() returns the measurement of delay_cycles cycles ago
  joint_stuck,       // the axis stops moving (speed factor 0)
  joint_slowed,      // the axis moves at `factor` of the commanded speed (following error grows)
  write_failure,     // write() returns `status` and the command is lost
  disconnect,        // read() and write() return disconnected: the backend is gone
};
[[nodiscard]] std::string_view to_string(FaultKind k) noexcept;

struct Fault {
  FaultKind kind = FaultKind::feedback_dropped;
  std::uint64_t at_cycle = 0;                    // first sim cycle it is active
  std::uint64_t cycles = 0;                      // active for this many cycles; 0 = to the end
  int axis = -1;                                 // joint_stuck / joint_slowed: which axis; -1 = all
  std::uint32_t delay_cycles = 1;                // feedback_delayed: N >= 1
  double factor = 0.5;                           // joint_slowed: in (0, 1)
  hal::Status status = hal::Status::comm_error;  // write_failure: the returned error

  [[nodiscard]] bool active(std::uint64_t cycle) const noexcept {
    return cycle >= at_cycle && (cycles == 0 || cycle < at_cycle + cycles);
  }
};

struct SimConfig {
  ServoParams servo;                     // every axis; axis i uses seed servo.seed + i
  std::vector<double> initial_position;  // [rad] per axis at activation; empty = all 0
  std::vector<Fault> faults;
};

class SimBackend final : public hal::Backend {
 public:
  // Validates servo parameters and faults that need no axis count (std::invalid_argument).
  explicit SimBackend(SimConfig config = {});

  [[nodiscard]] std::string_view type() const noexcept override { return "sim"; }
  [[nodiscard]] bool accepts(hal::CommandKind kind) const noexcept override;
  void validate(const hal::BackendSetup& setup) const override;
  void configure(const hal::BackendSetup& setup) override;
  void activate() override;
  [[nodiscard]] hal::Status read(const hal::CycleTime& time, hal::Feedback& out) noexcept override;
  [[nodiscard]] hal::Status write(const hal::CycleTime& time, const Setpoint& sp) noexcept override;
  void stop() noexcept override;
  void deactivate() noexcept override;
  [[nodiscard]] std::vector<std::pair<std::string, double>> counters() const override;

  // Adds a fault (before activate()). Throws std::invalid_argument for a bad one.
  void inject(const Fault& fault);

  // Inspection for tests and the report.
  [[nodiscard]] bool enabled() const noexcept { return enabled_; }
  [[nodiscard]] bool stopped() const noexcept { return stopped_; }
  [[nodiscard]] std::size_t axis_count() const noexcept { return axes_; }
  [[nodiscard]] const ServoModel& axis(std::size_t i) const { return servos_.at(i); }
  [[nodiscard]] std::uint64_t cycle() const noexcept { return cycle_; }

 private:
  struct Sample {
    std::int64_t stamp_ns = 0;
    std::array<double, kMaxAxes> position{};
    std::array<double, kMaxAxes> velocity{};
  };
  void validate_fault(const Fault& fault) const;
  void measure_into(Sample& s) const noexcept;
  [[nodiscard]] bool any_active(FaultKind kind) const noexcept;
  void seed_clock(std::int64_t now_ns) noexcept;  // the first cyclic call's time after activate()

  SimConfig config_;
  hal::BackendSetup setup_;
  std::size_t axes_ = 0;
  bool configured_ = false;
  bool enabled_ = false;
  bool stopped_ = false;
  std::int64_t period_ns_ = 1'000'000;
  std::uint64_t cycle_ = 0;
  std::vector<ServoModel> servos_;
  std::vector<Sample> history_;  // measurements of the last history_.size() cycles, by cycle
  Sample frozen_{};
  bool frozen_taken_ = false;
  std::int64_t last_read_stamp_ = -1;
  std::int64_t stepped_to_ns_ = 0;  // clock time the axes have been simulated up to
  bool clock_seeded_ = false;

  // counters
  std::uint64_t reads_ = 0;
  std::uint64_t writes_ = 0;
  std::uint64_t write_failures_ = 0;
  std::uint64_t dropped_reads_ = 0;
  std::uint64_t frozen_reads_ = 0;
  std::uint64_t delayed_reads_ = 0;
  std::uint64_t disconnected_calls_ = 0;
};

}  // namespace rotrax::sim
