// libFuzzer target: one target stream line (rotrax/stream/target_line.hpp). Properties: never a
// crash; a line with an error carries nothing (kind ignored); a valid orientation is a finite unit
// quaternion with a finite omega within its bound; a speed is in [0, 1]; a time in [0, kMaxTime];
// a plan path is non-empty and fits the line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "rotrax/stream/target_line.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rotrax::stream;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  const ParsedLine p = parse_target_line(text);
  const TargetLine& t = p.line;
  if (p.error != LineError::none) {
    if (t.kind != LineKind::ignored) std::abort();
    return 0;
  }
  if (t.has_time && !(t.time >= 0.0 && t.time <= kMaxTime)) std::abort();
  switch (t.kind) {
    case LineKind::orientation:
      if (!t.q.coeffs().allFinite() || std::abs(t.q.norm() - 1.0) > 1e-9) std::abort();
      if (!t.omega.allFinite() || t.omega.norm() > kMaxOmega) std::abort();
      break;
    case LineKind::speed:
      if (!(t.speed >= 0.0 && t.speed <= 1.0)) std::abort();
      break;
    case LineKind::plan:
      if (t.path_length == 0 || t.path_length > kMaxLineLength) std::abort();
      break;
    case LineKind::stop:
    case LineKind::ignored: break;
  }
  return 0;
}
