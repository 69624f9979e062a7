// One line (or UDP datagram) of the target stream of `rotrax run --targets` (issue 14; README
// "Online motion"). The grammar, exactly:
//   line   := [ "@" TIME "," ] body
//   body   := "quat," W "," X "," Y "," Z [ omega ]
//           | "euler:" SEQ "," A "," B "," C [ ",deg" ] [ omega ]
//           | "rotvec," X "," Y "," Z [ omega ]
//           | "speed," FACTOR
//           | "stop"
//           | "plan," FILE
//   omega  := ";omega," X "," Y "," Z          (world frame [rad/s], a feed-forward)
// Numbers are decimal (std::from_chars, general format: no '+', no hex, no spaces) and finite.
// SEQ is an Euler sequence in scipy's notation (xyz static, XYZ rotating). Angles are radians unless
// ",deg". A trailing "\n" or "\r\n" is allowed; an empty line or one starting with '#' is ignored.
// Bounds: at most kMaxLineLength bytes; TIME in [0, 86400] s; FACTOR in [0, 1]; |omega| <= 100 rad/s;
// quaternion norm in [1e-6, 1e6] before normalising; |angle| and |rotvec| <= 1e4 rad. FILE: 1 or
// more bytes, no control character. Anything else is a named error and moves nothing.
// Pure, no allocation, noexcept (fuzzed by tests/fuzz/fuzz_target_line.cpp).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <Eigen/Geometry>

namespace rotrax::stream {

inline constexpr std::size_t kMaxLineLength = 512;  // [bytes] without the line end
inline constexpr double kMaxTime = 86'400.0;        // [s] @T
inline constexpr double kMaxOmega = 100.0;          // [rad/s] ;omega (bounds::kMaxAngularVelocity)
inline constexpr double kMaxAngle = 1e4;            // [rad] Euler angles, rotation vectors

enum class LineKind : std::uint8_t { ignored, orientation, speed, stop, plan };

enum class LineError : std::uint8_t {
  none,
  too_long,        // more than kMaxLineLength bytes
  unknown_kind,    // not quat / euler:SEQ / rotvec / speed / stop / plan
  bad_number,      // a field that is not a decimal number
  not_finite,      // nan or inf
  missing_field,   // fewer fields than the kind needs
  extra_field,     // more fields than the kind takes
  bad_sequence,    // euler:SEQ is not one of the 24 conventions
  bad_quaternion,  // norm outside [1e-6, 1e6]
  out_of_range,    // a value beyond its bound (time, factor, angle, omega)
  bad_time,        // "@" without a number and a comma
  bad_path,        // plan, with an empty name or a control character
  bad_character,   // a control character or a byte outside ASCII in the line
};
[[nodiscard]] std::string_view to_string(LineError e) noexcept;

// What a line says; fixed size, no heap member (it crosses the reader's queue as is).
struct TargetLine {
  LineKind kind = LineKind::ignored;
  bool has_time = false;
  double time = 0.0;                                      // [s] from the start of the run (@T)
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  // unit, for orientation
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();        // [rad/s] world, for orientation
  double speed = 1.0;                                     // for speed
  std::uint16_t path_length = 0;                          // for plan: bytes of path
  std::array<char, kMaxLineLength> path{};                // not NUL-terminated
  std::int16_t plan_slot = -1;  // for plan: the PlanStore slot the reader loaded it into (-1: none)
  [[nodiscard]] std::string_view plan_path() const noexcept { return {path.data(), path_length}; }
};

struct ParsedLine {
  TargetLine line;
  LineError error = LineError::none;
  std::size_t column = 0;  // 0-based byte offset of the error
};

[[nodiscard]] ParsedLine parse_target_line(std::string_view text) noexcept;

}  // namespace rotrax::stream
