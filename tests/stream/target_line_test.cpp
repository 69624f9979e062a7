// The target line grammar (rotrax/stream/target_line.hpp): every form it accepts, with its value,
// and the named error of each way a line can be wrong.
#include "rotrax/stream/target_line.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "rotrax/math/euler.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax::stream {
namespace {

ParsedLine ok(const std::string& text) {
  const ParsedLine p = parse_target_line(text);
  EXPECT_EQ(p.error, LineError::none) << text << ": " << to_string(p.error) << " at " << p.column;
  return p;
}

LineError error_of(const std::string& text) { return parse_target_line(text).error; }

TEST(TargetLine, quaternions_are_normalised_w_first) {
  const ParsedLine p = ok("quat,2,0,0,0\n");
  EXPECT_EQ(p.line.kind, LineKind::orientation);
  EXPECT_FALSE(p.line.has_time);
  EXPECT_DOUBLE_EQ(p.line.q.w(), 1.0);
  const ParsedLine r = ok("quat,0.7071067811865476,0,0,0.7071067811865476");
  EXPECT_NEAR(angular_distance(r.line.q, from_rotvec(Eigen::Vector3d(0, 0, M_PI / 2))), 0.0, 1e-12);
  EXPECT_EQ(r.line.omega, Eigen::Vector3d::Zero());
}

TEST(TargetLine, euler_in_radians_or_degrees_with_any_of_the_24_sequences) {
  const ParsedLine rad = ok("euler:ZYX,0.5,0.2,-0.1");
  const ParsedLine deg = ok("euler:ZYX,28.64788975654116,11.459155902616464,-5.729577951308232,deg");
  EXPECT_NEAR(angular_distance(rad.line.q, deg.line.q), 0.0, 1e-12);
  EXPECT_NEAR(angular_distance(rad.line.q, from_euler(Eigen::Vector3d(0.5, 0.2, -0.1), EulerConvention::ZYX)), 0.0,
              1e-12);
  for (const EulerConvention& c : EulerConvention::all()) ok("euler:" + c.name() + ",0.1,0.2,0.3");
  EXPECT_EQ(error_of("euler:ZYZY,1,2,3"), LineError::bad_sequence);
  EXPECT_EQ(error_of("euler:ZYz,1,2,3"), LineError::bad_sequence);
  EXPECT_EQ(error_of("euler:ZZX,1,2,3"), LineError::bad_sequence);
  EXPECT_EQ(error_of("euler:ZYX,1,2,3,rad"), LineError::extra_field);
}

TEST(TargetLine, rotvec_omega_time_speed_stop_plan) {
  const ParsedLine p = ok("@1.25,rotvec,0,0,1;omega,0.1,0,-0.2\r\n");
  EXPECT_TRUE(p.line.has_time);
  EXPECT_DOUBLE_EQ(p.line.time, 1.25);
  EXPECT_NEAR(angular_distance(p.line.q, from_rotvec(Eigen::Vector3d(0, 0, 1))), 0.0, 1e-12);
  EXPECT_EQ(p.line.omega, Eigen::Vector3d(0.1, 0, -0.2));
  EXPECT_DOUBLE_EQ(ok("speed,0.3").line.speed, 0.3);
  EXPECT_EQ(ok("speed,0").line.kind, LineKind::speed);
  EXPECT_EQ(ok("@2,stop").line.kind, LineKind::stop);
  const ParsedLine plan = ok("plan,config/plan example.yaml");
  EXPECT_EQ(plan.line.kind, LineKind::plan);
  EXPECT_EQ(plan.line.plan_path(), "config/plan example.yaml");
  EXPECT_EQ(ok("").line.kind, LineKind::ignored);
  EXPECT_EQ(ok("# a comment, 1,2,3").line.kind, LineKind::ignored);
}

TEST(TargetLine, every_bad_line_has_a_named_error) {
  EXPECT_EQ(error_of("quat,1,0,0"), LineError::missing_field);
  EXPECT_EQ(error_of("quat,1,0,0,0,0"), LineError::extra_field);
  EXPECT_EQ(error_of("quat,1,0,0,x"), LineError::bad_number);
  EXPECT_EQ(error_of("quat,1,0,0,+1"), LineError::bad_number);
  EXPECT_EQ(error_of("quat, 1,0,0,0"), LineError::bad_number);
  EXPECT_EQ(error_of("quat,1,0,0,nan"), LineError::not_finite);
  EXPECT_EQ(error_of("quat,inf,0,0,0"), LineError::not_finite);
  EXPECT_EQ(error_of("quat,1e999,0,0,0"), LineError::out_of_range);
  EXPECT_EQ(error_of("quat,0,0,0,0"), LineError::bad_quaternion);
  EXPECT_EQ(error_of("quat,1e7,0,0,0"), LineError::bad_quaternion);
  EXPECT_EQ(error_of("rotvec,1e5,0,0"), LineError::out_of_range);
  EXPECT_EQ(error_of("rotvec,0,0,1;omega,200,0,0"), LineError::out_of_range);
  EXPECT_EQ(error_of("rotvec,0,0,1;omeg,1,0,0"), LineError::unknown_kind);
  EXPECT_EQ(error_of("speed,1.5"), LineError::out_of_range);
  EXPECT_EQ(error_of("speed,-0.1"), LineError::out_of_range);
  EXPECT_EQ(error_of("speed"), LineError::missing_field);
  EXPECT_EQ(error_of("stop,now"), LineError::extra_field);
  EXPECT_EQ(error_of("stopp"), LineError::unknown_kind);
  EXPECT_EQ(error_of("plan,"), LineError::bad_path);
  EXPECT_EQ(error_of("go,1,2,3"), LineError::unknown_kind);
  EXPECT_EQ(error_of("@,stop"), LineError::bad_time);
  EXPECT_EQ(error_of("@1 stop"), LineError::bad_number);
  EXPECT_EQ(error_of("@-1,stop"), LineError::out_of_range);
  EXPECT_EQ(error_of("@1e9,stop"), LineError::out_of_range);
  EXPECT_EQ(error_of("@1,@2,stop"), LineError::unknown_kind);
  EXPECT_EQ(error_of("stop\tnow"), LineError::bad_character);
  EXPECT_EQ(error_of(std::string("quat,1,0,0,0\0", 13)), LineError::bad_character);
  EXPECT_EQ(error_of("quat,1,0,0,0\n\n"), LineError::bad_character);
  EXPECT_EQ(error_of("\xc3\xa9"), LineError::bad_character);
  EXPECT_EQ(error_of("#" + std::string(kMaxLineLength, 'x')), LineError::too_long);
  EXPECT_EQ(error_of(std::string(kMaxLineLength, '#') + "\r\n"), LineError::none);
  // A bad line carries nothing to act on.
  const ParsedLine p = parse_target_line("@3,quat,1,0,0,nan");
  EXPECT_EQ(p.line.kind, LineKind::ignored);
  EXPECT_EQ(p.column, 14U);
}

}  // namespace
}  // namespace rotrax::stream
