// The simulated servo axis: convergence, limits, quantization, seeded noise, stuck/slowed hooks.
#include "backend/servo_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rotrax::sim {
namespace {

constexpr double kDt = 1e-3;  // [s]

TEST(ServoModel, step_response_converges_to_the_target) {
  ServoModel m(ServoParams{.bandwidth_hz = 10.0, .lag_s = 0.0});
  m.command(1.0);
  // Without lag the loop is first order: e(t) = exp(-2 pi f t), exactly at the steps.
  for (int k = 0; k < 100; ++k) m.step(kDt);
  EXPECT_NEAR(1.0 - m.position(), std::exp(-2.0 * std::numbers::pi * 10.0 * 0.1), 1e-12);
  for (int k = 0; k < 2000; ++k) m.step(kDt);
  EXPECT_NEAR(m.position(), 1.0, 1e-9);
}

TEST(ServoModel, velocity_feed_forward_tracks_a_ramp_without_lag_error) {
  ServoModel m(ServoParams{.bandwidth_hz = 20.0, .lag_s = 0.0});
  for (int k = 1; k <= 2000; ++k) {
    m.command(0.5 * k * kDt, 0.5);
    m.step(kDt);
  }
  EXPECT_NEAR(m.position(), 1.0, 1e-9);
}

TEST(ServoModel, velocity_and_acceleration_limits_hold_on_a_large_step) {
  ServoModel m(ServoParams{.bandwidth_hz = 50.0, .lag_s = 0.001, .max_velocity = 2.0, .max_acceleration = 20.0});
  m.command(5.0);
  double v_prev = 0.0;
  for (int k = 0; k < 5000; ++k) {
    m.step(kDt);
    EXPECT_LE(std::abs(m.velocity()), 2.0 + 1e-12);
    EXPECT_LE(std::abs(m.velocity() - v_prev), 20.0 * kDt + 1e-12);
    v_prev = m.velocity();
  }
  EXPECT_NEAR(m.position(), 5.0, 1e-3);
}

TEST(ServoModel, encoder_quantizes_the_measurement) {
  ServoModel m(ServoParams{.encoder_resolution = 0.01});
  m.reset(0.123456);
  EXPECT_DOUBLE_EQ(m.position(), 0.123456);
  EXPECT_NEAR(m.measured_position(), 0.12, 1e-15);
}

TEST(ServoModel, same_seed_gives_the_same_noise_and_another_seed_differs) {
  ServoParams p{.noise_stddev = 1e-3, .seed = 42};
  ServoModel a(p), b(p);
  p.seed = 43;
  ServoModel c(p);
  bool differs = false;
  double sum_sq = 0.0;
  constexpr int kN = 20000;
  for (int k = 0; k < kN; ++k) {
    a.step(kDt);
    b.step(kDt);
    c.step(kDt);
    EXPECT_EQ(a.measured_position(), b.measured_position());
    differs = differs || a.measured_position() != c.measured_position();
    sum_sq += a.measured_position() * a.measured_position();
  }
  EXPECT_TRUE(differs);
  // Sample standard deviation of N(0, 1e-6) over 20000 draws: within 3 % (about 4 sigma).
  EXPECT_NEAR(std::sqrt(sum_sq / kN), 1e-3, 3e-5);
}

TEST(ServoModel, stuck_axis_does_not_move_and_slowed_axis_lags) {
  ServoModel stuck, slowed, healthy;
  stuck.set_speed_factor(0.0);
  slowed.set_speed_factor(0.3);
  for (int k = 1; k <= 500; ++k) {
    for (ServoModel* m : {&stuck, &slowed, &healthy}) {
      m->command(k * kDt, 1.0);
      m->step(kDt);
    }
  }
  EXPECT_EQ(stuck.position(), 0.0);
  EXPECT_LT(slowed.position(), 0.5 * healthy.position());
  EXPECT_NEAR(healthy.position(), 0.5, 0.01);
}

TEST(ServoModel, invalid_parameters_are_refused_by_name) {
  try {
    ServoModel m(ServoParams{.bandwidth_hz = 0.0});
    FAIL() << "accepted a zero bandwidth";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bandwidth_hz"), std::string::npos);
  }
  EXPECT_THROW(ServoModel(ServoParams{.max_velocity = -1.0}), std::invalid_argument);
  EXPECT_THROW(ServoModel(ServoParams{.noise_stddev = NAN}), std::invalid_argument);
}

TEST(ServoModel, non_positive_dt_leaves_the_state_unchanged) {
  ServoModel m;
  m.command(1.0);
  m.step(0.0);
  m.step(-1.0);
  EXPECT_EQ(m.position(), 0.0);
}

}  // namespace
}  // namespace rotrax::sim
