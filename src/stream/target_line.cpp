// The target line grammar (rotrax/stream/target_line.hpp): a small cursor over the line, one
// function per production, every failure a named error at its column.
#include "rotrax/stream/target_line.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string>

#include "rotrax/math/euler.hpp"
#include "rotrax/math/rotation.hpp"

namespace rotrax::stream {

std::string_view to_string(LineError e) noexcept {
  switch (e) {
    case LineError::none: return "none";
    case LineError::too_long: return "too_long";
    case LineError::unknown_kind: return "unknown_kind";
    case LineError::bad_number: return "bad_number";
    case LineError::not_finite: return "not_finite";
    case LineError::missing_field: return "missing_field";
    case LineError::extra_field: return "extra_field";
    case LineError::bad_sequence: return "bad_sequence";
    case LineError::bad_quaternion: return "bad_quaternion";
    case LineError::out_of_range: return "out_of_range";
    case LineError::bad_time: return "bad_time";
    case LineError::bad_path: return "bad_path";
    case LineError::bad_character: return "bad_character";
  }
  return "unknown";
}

namespace {

class Cursor {
 public:
  explicit Cursor(std::string_view s) noexcept : s_(s) {}
  [[nodiscard]] bool done() const noexcept { return i_ >= s_.size(); }
  [[nodiscard]] std::size_t pos() const noexcept { return i_; }
  [[nodiscard]] std::string_view rest() const noexcept { return s_.substr(i_); }
  bool eat(std::string_view word) noexcept {
    if (s_.substr(i_, word.size()) != word) return false;
    i_ += word.size();
    return true;
  }
  // A number up to the next ',' or ';' or the end; the error is set on failure.
  bool number(double& out, LineError& err) noexcept {
    std::size_t end = i_;
    while (end < s_.size() && s_[end] != ',' && s_[end] != ';') ++end;
    if (end == i_) {
      err = LineError::missing_field;
      return false;
    }
    const char* first = s_.data() + i_;
    const char* last = s_.data() + end;
    const auto [ptr, ec] = std::from_chars(first, last, out, std::chars_format::general);
    if (ec == std::errc::result_out_of_range) {
      err = LineError::out_of_range;
      return false;
    }
    if (ec != std::errc() || ptr != last) {
      err = LineError::bad_number;
      return false;
    }
    if (!std::isfinite(out)) {
      err = LineError::not_finite;
      return false;
    }
    i_ = end;
    return true;
  }

 private:
  std::string_view s_;
  std::size_t i_ = 0;
};

struct Fail {
  LineError error;
  std::size_t column;
};

// n numbers, each preceded by a ','.
std::optional<Fail> fields(Cursor& c, double* out, int n) {
  for (int k = 0; k < n; ++k) {
    if (!c.eat(",")) return Fail{c.done() ? LineError::missing_field : LineError::bad_number, c.pos()};
    LineError err = LineError::none;
    const std::size_t at = c.pos();
    if (!c.number(out[k], err)) return Fail{err, at};
  }
  return std::nullopt;
}

std::optional<Fail> omega_suffix(Cursor& c, TargetLine& t) {
  if (c.done()) return std::nullopt;
  const std::size_t at = c.pos();
  if (!c.eat(";omega")) return Fail{c.rest().front() == ',' ? LineError::extra_field : LineError::unknown_kind, at};
  double w[3];
  if (auto f = fields(c, w, 3)) return f;
  t.omega = Eigen::Vector3d(w[0], w[1], w[2]);
  if (!(t.omega.norm() <= kMaxOmega)) return Fail{LineError::out_of_range, at};
  return std::nullopt;
}

std::optional<Fail> body(Cursor& c, TargetLine& t) {
  const std::size_t at = c.pos();
  if (c.eat("quat")) {
    double v[4];
    if (auto f = fields(c, v, 4)) return f;
    const Eigen::Vector4d coeffs(v[1], v[2], v[3], v[0]);  // Eigen stores x, y, z, w
    const double n = coeffs.stableNorm();
    if (!(n >= 1e-6 && n <= 1e6)) return Fail{LineError::bad_quaternion, at};
    t.q = Eigen::Quaterniond(coeffs / n);
    t.kind = LineKind::orientation;
    return omega_suffix(c, t);
  }
  if (c.eat("euler:")) {
    const std::string_view rest = c.rest();
    const std::size_t comma = rest.find(',');
    const std::string_view seq = rest.substr(0, comma);
    std::optional<EulerConvention> conv;
    if (seq.size() == 3) conv = EulerConvention::parse(seq);
    if (!conv) return Fail{LineError::bad_sequence, c.pos()};
    c.eat(seq);
    double a[3];
    if (auto f = fields(c, a, 3)) return f;
    double scale = 1.0;
    if (c.eat(",deg")) {
      scale = M_PI / 180.0;
    }
    for (double& x : a) {
      x *= scale;
      if (!(std::abs(x) <= kMaxAngle)) return Fail{LineError::out_of_range, at};
    }
    t.q = from_euler(Eigen::Vector3d(a[0], a[1], a[2]), *conv).normalized();
    t.kind = LineKind::orientation;
    return omega_suffix(c, t);
  }
  if (c.eat("rotvec")) {
    double v[3];
    if (auto f = fields(c, v, 3)) return f;
    const Eigen::Vector3d r(v[0], v[1], v[2]);
    if (!(r.norm() <= kMaxAngle)) return Fail{LineError::out_of_range, at};
    t.q = from_rotvec(r).normalized();
    t.kind = LineKind::orientation;
    return omega_suffix(c, t);
  }
  if (c.eat("speed")) {
    double f = 0.0;
    if (auto e = fields(c, &f, 1)) return e;
    if (!(f >= 0.0 && f <= 1.0)) return Fail{LineError::out_of_range, at};
    t.speed = f;
    t.kind = LineKind::speed;
    return std::nullopt;
  }
  if (c.eat("stop")) {
    t.kind = LineKind::stop;
    return std::nullopt;
  }
  if (c.eat("plan,")) {
    const std::string_view path = c.rest();
    if (path.empty()) return Fail{LineError::bad_path, c.pos()};
    for (std::size_t k = 0; k < path.size(); ++k) {
      if (path[k] == '\0') return Fail{LineError::bad_path, c.pos() + k};
    }
    path.copy(t.path.data(), path.size());
    t.path_length = static_cast<std::uint16_t>(path.size());
    c.eat(path);
    t.kind = LineKind::plan;
    return std::nullopt;
  }
  return Fail{LineError::unknown_kind, at};
}

}  // namespace

ParsedLine parse_target_line(std::string_view text) noexcept {
  ParsedLine out;
  if (!text.empty() && text.back() == '\n') text.remove_suffix(1);
  if (!text.empty() && text.back() == '\r') text.remove_suffix(1);
  if (text.size() > kMaxLineLength) {
    out.error = LineError::too_long;
    out.column = kMaxLineLength;
    return out;
  }
  for (std::size_t k = 0; k < text.size(); ++k) {
    const auto b = static_cast<unsigned char>(text[k]);
    if (b < 0x20 || b >= 0x7F) {
      out.error = LineError::bad_character;
      out.column = k;
      return out;
    }
  }
  if (text.empty() || text.front() == '#') return out;  // ignored
  Cursor c(text);
  TargetLine& t = out.line;
  if (c.eat("@")) {
    LineError err = LineError::none;
    const std::size_t at = c.pos();
    if (!c.number(t.time, err)) {
      out.error = err == LineError::missing_field ? LineError::bad_time : err;
      out.column = at;
      return out;
    }
    if (!(t.time >= 0.0 && t.time <= kMaxTime)) {
      out.error = LineError::out_of_range;
      out.column = at;
      return out;
    }
    if (!c.eat(",")) {
      out.error = LineError::bad_time;
      out.column = c.pos();
      return out;
    }
    t.has_time = true;
  }
  if (const auto f = body(c, t)) {
    out.error = f->error;
    out.column = f->column;
    out.line = TargetLine{};
    return out;
  }
  if (!c.done()) {
    out.error = c.rest().front() == ',' || c.rest().front() == ';' ? LineError::extra_field : LineError::unknown_kind;
    out.column = c.pos();
    out.line = TargetLine{};
  }
  return out;
}

}  // namespace rotrax::stream
