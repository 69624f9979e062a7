// One simulated servo axis: a position loop of given bandwidth with velocity feed-forward, a
// first-order velocity lag, velocity and acceleration limits, encoder quantization and seeded
// Gaussian measurement noise. Stepped with an explicit dt; allocation-free and deterministic.
//
// Dynamics per step (dt [s]). A command is where the axis should be at the end of the coming
// step, moving at v_ff, so the reference at the start of the step is r0 = target - v_ff dt (the
// drive interpolates between setpoints, like CiA 402 cyclic synchronous position):
//   e = r0 - position
//   v_loop = e * (1 - exp(-wc dt)) / dt            wc = 2 pi bandwidth_hz [rad/s]
//     (the exact step of the first-order loop de/dt = -wc e, so it is stable for any dt; for
//      wc dt << 1 it is the familiar wc e), limited to sqrt(2 max_acceleration |e|) (the speed
//      that can still be shed over the error: no overshoot on large steps)
//   v_cmd = v_ff + v_loop
//   v_cmd clamped to +-max_velocity; with a speed factor f < 1 (a fault) also to +-f |v_ff|
//   v_new = v + (v_cmd - v) (1 - exp(-dt / lag_s))  (exact first-order lag; lag_s = 0: v_new = v_cmd)
//   |v_new - v| <= max_acceleration dt,  |v_new| <= max_velocity
//   position += v_new dt   (the velocity reached is held over the step; with lag_s = 0 and no
//                           limit active a ramp with matching v_ff is followed exactly)
// Measurement after the step: round(position / encoder_resolution) * encoder_resolution plus
// N(0, noise_stddev^2) drawn from a seeded std::mt19937_64 (Box-Muller, fully specified, so the
// same seed gives the same stream on every platform). Measured velocity is the true velocity
// (drives report a filtered estimate; the loop only uses position for tracking error).
#pragma once

#include <cstdint>
#include <random>

namespace rotrax::sim {

struct ServoParams {
  double bandwidth_hz = 25.0;       // [Hz] position-loop bandwidth; > 0
  double lag_s = 0.002;             // [s] velocity-loop time constant; >= 0 (0 = none)
  double max_velocity = 0.0;        // [rad/s] >= 0; 0 = no limit
  double max_acceleration = 0.0;    // [rad/s^2] >= 0; 0 = no limit
  double encoder_resolution = 0.0;  // [rad] per count, >= 0; 0 = continuous
  double noise_stddev = 0.0;        // [rad] measurement noise, >= 0
  std::uint64_t seed = 1;           // noise stream
};

// Throws std::invalid_argument naming the parameter when one is out of range (NaN included).
void validate(const ServoParams& params);

class ServoModel {
 public:
  // Starts at rest at position 0. Throws std::invalid_argument (see validate()).
  explicit ServoModel(const ServoParams& params = {});

  // Places the axis at rest at `position` [rad], commands it to hold there, restarts the noise
  // stream from the seed and clears the speed factor to 1.
  void reset(double position) noexcept;

  // New target [rad] and velocity feed-forward [rad/s], held until the next command.
  void command(double target, double velocity_ff = 0.0) noexcept;
  // Holds the current true position with zero feed-forward (decelerates within the limits).
  void hold() noexcept;

  // Fault hook: 1 healthy; in (0, 1) slowed (|velocity| at most factor * |v_ff|, so the following
  // error grows with the motion); 0 stuck (the axis stops moving at once).
  void set_speed_factor(double factor) noexcept;

  // Advances the model by dt [s] (> 0; other values leave it unchanged) and takes a measurement.
  void step(double dt) noexcept;

  [[nodiscard]] double position() const noexcept { return position_; }               // [rad] true
  [[nodiscard]] double velocity() const noexcept { return velocity_; }               // [rad/s] true
  [[nodiscard]] double measured_position() const noexcept { return measured_pos_; }  // [rad]
  [[nodiscard]] double measured_velocity() const noexcept { return measured_vel_; }  // [rad/s]
  [[nodiscard]] double target() const noexcept { return target_; }                   // [rad]
  [[nodiscard]] const ServoParams& params() const noexcept { return params_; }

 private:
  [[nodiscard]] double quantize(double value) const noexcept;
  [[nodiscard]] double gaussian() noexcept;
  void measure() noexcept;

  ServoParams params_;
  double position_ = 0.0;
  double velocity_ = 0.0;
  double target_ = 0.0;
  double velocity_ff_ = 0.0;
  double speed_factor_ = 1.0;
  double measured_pos_ = 0.0;
  double measured_vel_ = 0.0;
  double spare_gaussian_ = 0.0;
  bool has_spare_ = false;
  std::mt19937_64 rng_;
};

}  // namespace rotrax::sim
