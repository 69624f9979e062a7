// Uses the installed public API: a quarter turn about z, halfway by slerp, is an eighth turn.
#include <cmath>
#include <cstdio>

#include <rotrax/math/rotation.hpp>
#include <rotrax/math/slerp.hpp>

int main() {
  const Eigen::Quaterniond a = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond b = rotrax::from_rotvec(Eigen::Vector3d(0.0, 0.0, M_PI / 2));
  const double angle = rotrax::angular_distance(a, rotrax::slerp(a, b, 0.5));
  std::printf("%.17g\n", angle);
  return std::abs(angle - M_PI / 4) < 1e-15 ? 0 : 1;
}
