// Benchmarks of the orientation math: ns per conversion in each direction and per slerp, with
// plain Eigen (Quaterniond::slerp, toRotationMatrix, Quaterniond(Matrix3d), AngleAxisd)
// measured in the same run as the baseline. Inputs cycle through 1024 seeded random rotations.
#include <array>
#include <cstddef>
#include <random>

#include <benchmark/benchmark.h>

#include "rotrax/math/euler.hpp"
#include "rotrax/math/rotation.hpp"
#include "rotrax/math/slerp.hpp"

namespace {

constexpr std::size_t n_inputs = 1024;  // power of two: index with a mask

struct Inputs {
  std::array<Eigen::Quaterniond, n_inputs> q;
  std::array<Eigen::Quaterniond, n_inputs> q2;
  std::array<Eigen::Matrix3d, n_inputs> m;
  std::array<Eigen::Vector3d, n_inputs> rotvec;
  std::array<rotrax::AxisAngle, n_inputs> axis_angle;
  std::array<Eigen::AngleAxisd, n_inputs> eigen_axis_angle;
  std::array<Eigen::Vector3d, n_inputs> euler_zyx;  // angles for ZYX (rotating)
  std::array<Eigen::Vector3d, n_inputs> euler_zxz;  // angles for zxz (static)
  std::array<double, n_inputs> u;
};

const rotrax::EulerConvention zyx_rotating{{rotrax::Axis::Z, rotrax::Axis::Y, rotrax::Axis::X},
                                           rotrax::AxesFrame::Rotating};
const rotrax::EulerConvention zxz_static{{rotrax::Axis::Z, rotrax::Axis::X, rotrax::Axis::Z},
                                         rotrax::AxesFrame::Static};

const Inputs& inputs() {
  static const Inputs in = [] {
    Inputs s;
    std::mt19937_64 gen(42);
    std::normal_distribution<double> n;
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    for (std::size_t i = 0; i < n_inputs; ++i) {
      s.q[i] = Eigen::Quaterniond(n(gen), n(gen), n(gen), n(gen)).normalized();
      s.q2[i] = Eigen::Quaterniond(n(gen), n(gen), n(gen), n(gen)).normalized();
      s.m[i] = rotrax::to_matrix(s.q[i]);
      s.rotvec[i] = rotrax::to_rotvec(s.q[i]);
      s.axis_angle[i] = rotrax::to_axis_angle(s.q[i]);
      s.eigen_axis_angle[i] = Eigen::AngleAxisd(s.axis_angle[i].angle, s.axis_angle[i].axis);
      s.euler_zyx[i] = rotrax::to_euler(s.q[i], zyx_rotating).angles;
      s.euler_zxz[i] = rotrax::to_euler(s.q[i], zxz_static).angles;
      s.u[i] = uni(gen);
    }
    return s;
  }();
  return in;
}

template <class F>
void run(benchmark::State& state, F&& f) {
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(f(i));
    i = (i + 1) & (n_inputs - 1);
  }
}

void quat_to_matrix(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_matrix(inputs().q[i]); });
}
void eigen_quat_to_matrix(benchmark::State& s) {
  run(s, [&](std::size_t i) { return inputs().q[i].toRotationMatrix(); });
}
void matrix_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::from_matrix(inputs().m[i]); });
}
void eigen_matrix_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return Eigen::Quaterniond(inputs().m[i]); });
}
void quat_to_euler_zyx(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_euler(inputs().q[i], zyx_rotating); });
}
void euler_zyx_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::from_euler(inputs().euler_zyx[i], zyx_rotating); });
}
void quat_to_euler_zxz(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_euler(inputs().q[i], zxz_static); });
}
void euler_zxz_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::from_euler(inputs().euler_zxz[i], zxz_static); });
}
void quat_to_euler_zyx_nearest(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_euler(inputs().q[i], zyx_rotating, inputs().euler_zyx[i]); });
}
void quat_to_rotvec(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_rotvec(inputs().q[i]); });
}
void rotvec_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::from_rotvec(inputs().rotvec[i]); });
}
void quat_to_axis_angle(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::to_axis_angle(inputs().q[i]); });
}
void eigen_quat_to_axis_angle(benchmark::State& s) {
  run(s, [&](std::size_t i) { return Eigen::AngleAxisd(inputs().q[i]); });
}
void axis_angle_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::from_axis_angle(inputs().axis_angle[i]); });
}
void eigen_axis_angle_to_quat(benchmark::State& s) {
  run(s, [&](std::size_t i) { return Eigen::Quaterniond(inputs().eigen_axis_angle[i]); });
}
void slerp(benchmark::State& s) {
  run(s, [&](std::size_t i) { return rotrax::slerp(inputs().q[i], inputs().q2[i], inputs().u[i]); });
}
void eigen_slerp(benchmark::State& s) {
  run(s, [&](std::size_t i) { return inputs().q[i].slerp(inputs().u[i], inputs().q2[i]); });
}

}  // namespace

BENCHMARK(quat_to_matrix);
BENCHMARK(eigen_quat_to_matrix);
BENCHMARK(matrix_to_quat);
BENCHMARK(eigen_matrix_to_quat);
BENCHMARK(quat_to_euler_zyx);
BENCHMARK(euler_zyx_to_quat);
BENCHMARK(quat_to_euler_zxz);
BENCHMARK(euler_zxz_to_quat);
BENCHMARK(quat_to_euler_zyx_nearest);
BENCHMARK(quat_to_rotvec);
BENCHMARK(rotvec_to_quat);
BENCHMARK(quat_to_axis_angle);
BENCHMARK(eigen_quat_to_axis_angle);
BENCHMARK(axis_angle_to_quat);
BENCHMARK(eigen_axis_angle_to_quat);
BENCHMARK(slerp);
BENCHMARK(eigen_slerp);
