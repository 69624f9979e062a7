// Test helpers for the control loop: a joint-space ramp source and a backend decorator that lets
// a test act at a given write (spend clock time, raise a stop request, watch setpoints).
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <functional>
#include <vector>

#include "rotrax/control/clock.hpp"
#include "rotrax/control/loop.hpp"
#include "rotrax/hal/backend.hpp"

namespace rotrax::test {

// Axis i moves from start[i] at constant velocity[i] [rad/s] for `duration` [s], then holds.
// Joints carry position and feed-forward; Euler angles carry the same values on the first 3 axes.
class RampSource final : public SetpointSource {
 public:
  RampSource(std::size_t axes, double duration, double start, double velocity)
      : axes_(axes), duration_(duration), start_(start), velocity_(velocity) {}
  [[nodiscard]] double duration() const noexcept override { return duration_; }
  [[nodiscard]] Setpoint at(double t, const Setpoint* /*previous*/) const noexcept override {
    Setpoint sp;
    sp.t = t;
    sp.joint_count = static_cast<std::uint8_t>(axes_);
    const bool moving = t < duration_;
    for (std::size_t i = 0; i < axes_; ++i) {
      sp.joint_pos[i] = start_ + velocity_ * t;
      sp.joint_vel[i] = moving ? velocity_ : 0.0;
      if (i < 3) {
        sp.euler[static_cast<Eigen::Index>(i)] = sp.joint_pos[i];
        sp.euler_vel[static_cast<Eigen::Index>(i)] = sp.joint_vel[i];
      }
    }
    return sp;
  }
  [[nodiscard]] double end_position() const noexcept { return start_ + velocity_ * duration_; }

 private:
  std::size_t axes_;
  double duration_, start_, velocity_;
};

// Forwards to a backend; calls on_write(n, sp) before the n-th write (0-based) and records the
// plan time of every setpoint written.
class WatchBackend : public hal::Backend {
 public:
  explicit WatchBackend(hal::Backend& inner, std::size_t reserve = 100'000) : inner_(inner) { times.reserve(reserve); }
  std::function<void(std::size_t, const Setpoint&)> on_write;
  std::vector<double> times;  // reserved: no allocation while recording up to `reserve` writes

  [[nodiscard]] std::string_view type() const noexcept override { return inner_.type(); }
  [[nodiscard]] bool accepts(hal::CommandKind k) const noexcept override { return inner_.accepts(k); }
  void configure(const hal::BackendSetup& s) override { inner_.configure(s); }
  void activate() override { inner_.activate(); }
  [[nodiscard]] hal::Status read(const hal::CycleTime& time, hal::Feedback& out) noexcept override {
    return inner_.read(time, out);
  }
  [[nodiscard]] hal::Status write(const hal::CycleTime& time, const Setpoint& sp) noexcept override {
    if (on_write) on_write(writes_, sp);
    ++writes_;
    if (times.size() < times.capacity()) times.push_back(sp.t);
    return inner_.write(time, sp);
  }
  void stop() noexcept override { inner_.stop(); }
  void deactivate() noexcept override { inner_.deactivate(); }
  [[nodiscard]] std::size_t writes() const noexcept { return writes_; }

 private:
  hal::Backend& inner_;
  std::size_t writes_ = 0;
};

inline LoopSetup joint_setup(std::size_t axes, double rate_hz = 1000.0) {
  LoopSetup s;
  s.stream = hal::CommandKind::joints;
  static constexpr const char* kNames[] = {"j0", "j1", "j2", "j3", "j4", "j5"};
  for (std::size_t i = 0; i < axes; ++i) s.axis_names.emplace_back(kNames[i]);
  s.rate_hz = rate_hz;
  return s;
}

}  // namespace rotrax::test
