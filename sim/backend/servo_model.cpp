#include "backend/servo_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace rotrax::sim {

namespace {

void require(bool ok, const char* name, double value, const char* expected) {
  if (!ok) {
    throw std::invalid_argument(std::string("servo parameter ") + name + " = " + std::to_string(value) + ": expected " +
                                expected);
  }
}

double clamp_abs(double value, double limit) noexcept { return limit > 0.0 ? std::clamp(value, -limit, limit) : value; }

}  // namespace

void validate(const ServoParams& p) {
  require(std::isfinite(p.bandwidth_hz) && p.bandwidth_hz > 0.0, "bandwidth_hz", p.bandwidth_hz, "> 0 [Hz]");
  require(std::isfinite(p.lag_s) && p.lag_s >= 0.0, "lag_s", p.lag_s, ">= 0 [s]");
  require(std::isfinite(p.max_velocity) && p.max_velocity >= 0.0, "max_velocity", p.max_velocity,
          ">= 0 [rad/s] (0 = no limit)");
  require(std::isfinite(p.max_acceleration) && p.max_acceleration >= 0.0, "max_acceleration", p.max_acceleration,
          ">= 0 [rad/s^2] (0 = no limit)");
  require(std::isfinite(p.encoder_resolution) && p.encoder_resolution >= 0.0, "encoder_resolution",
          p.encoder_resolution, ">= 0 [rad] (0 = continuous)");
  require(std::isfinite(p.noise_stddev) && p.noise_stddev >= 0.0, "noise_stddev", p.noise_stddev, ">= 0 [rad]");
}

ServoModel::ServoModel(const ServoParams& params) : params_(params), rng_(params.seed) {
  validate(params_);
  reset(0.0);
}

void ServoModel::reset(double position) noexcept {
  position_ = position;
  velocity_ = 0.0;
  target_ = position;
  velocity_ff_ = 0.0;
  speed_factor_ = 1.0;
  rng_.seed(params_.seed);
  has_spare_ = false;
  measure();
}

void ServoModel::command(double target, double velocity_ff) noexcept {
  target_ = target;
  velocity_ff_ = velocity_ff;
}

void ServoModel::hold() noexcept { command(position_, 0.0); }

void ServoModel::set_speed_factor(double factor) noexcept { speed_factor_ = std::clamp(factor, 0.0, 1.0); }

void ServoModel::step(double dt) noexcept {
  if (!(dt > 0.0) || !std::isfinite(dt)) return;
  const double wc = 2.0 * std::numbers::pi * params_.bandwidth_hz;  // [rad/s]
  const double error = target_ - velocity_ff_ * dt - position_;     // [rad] against r0
  // Exact step of de/dt = -wc e: e shrinks by exp(-wc dt), i.e. moves e (1 - exp(-wc dt)) in dt.
  double v_loop = error * (-std::expm1(-wc * dt)) / dt;
  if (params_.max_acceleration > 0.0) {
    // Braking curve: the correction never asks for more speed than can be shed over the remaining
    // error at max_acceleration (v^2 = 2 a |e|), so a large error is closed without overshoot.
    v_loop = clamp_abs(v_loop, std::sqrt(2.0 * params_.max_acceleration * std::abs(error)));
  }
  double v_cmd = clamp_abs(velocity_ff_ + v_loop, params_.max_velocity);
  if (speed_factor_ < 1.0) {
    const double cap = speed_factor_ * std::abs(velocity_ff_);
    v_cmd = std::clamp(v_cmd, -cap, cap);
  }
  double v_new = v_cmd;
  if (params_.lag_s > 0.0) v_new = velocity_ + (v_cmd - velocity_) * (-std::expm1(-dt / params_.lag_s));
  if (params_.max_acceleration > 0.0) {
    v_new = velocity_ + clamp_abs(v_new - velocity_, params_.max_acceleration * dt);
  }
  v_new = clamp_abs(v_new, params_.max_velocity);
  if (speed_factor_ == 0.0) v_new = 0.0;  // stuck: the axis is blocked, not decelerating
  position_ += v_new * dt;
  velocity_ = v_new;
  measure();
}

double ServoModel::quantize(double value) const noexcept {
  const double r = params_.encoder_resolution;
  return r > 0.0 ? std::round(value / r) * r : value;
}

double ServoModel::gaussian() noexcept {
  // Box-Muller on two uniforms from the top 53 bits: u1 in (0, 1] so log(u1) is finite.
  if (has_spare_) {
    has_spare_ = false;
    return spare_gaussian_;
  }
  constexpr double kScale = 0x1.0p-53;
  const double u1 = (static_cast<double>(rng_() >> 11) + 1.0) * kScale;
  const double u2 = static_cast<double>(rng_() >> 11) * kScale;
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2.0 * std::numbers::pi * u2;
  spare_gaussian_ = radius * std::sin(angle);
  has_spare_ = true;
  return radius * std::cos(angle);
}

void ServoModel::measure() noexcept {
  measured_pos_ = quantize(position_);
  if (params_.noise_stddev > 0.0) measured_pos_ += params_.noise_stddev * gaussian();
  measured_vel_ = velocity_;
}

}  // namespace rotrax::sim
