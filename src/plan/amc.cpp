// CMU AMC reader: frame numbers on their own line, then "bone v1 v2 ..." lines (degrees).
// The root line is "root tx ty tz rx ry rz" (ASF order TX TY TZ RX RY RZ); a 3-value bone line
// is "rx ry rz". Orientation R = Rz(rz) Ry(ry) Rx(rx) = "xyz" static with angles (rx, ry, rz).
#include "rotrax/plan/amc.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <optional>
#include <string_view>

#include "rotrax/io/input.hpp"
#include "rotrax/math/euler.hpp"

namespace rotrax {
namespace {

bool is_frame_number(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// Whitespace-separated tokens of a line (views into it); at most `max` are kept.
std::size_t split(std::string_view line, std::string_view* out, std::size_t max) {
  std::size_t n = 0;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t' && line[j] != '\r') ++j;
    if (n < max) out[n] = line.substr(i, j - i);
    ++n;
    i = j;
  }
  return n;
}

double number(std::string_view s, const std::string& where) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v)) {
    throw AmcError(where + ": expected a finite number, got " + io::excerpt(s));
  }
  return v;
}

}  // namespace

std::vector<Waypoint> read_amc_waypoints(const std::filesystem::path& file, const AmcSelection& sel) {
  const std::string name = io::show_path(file);
  if (sel.every < 1) throw AmcError(name + ": every must be >= 1");
  if (!(sel.fps > 0.0) || !std::isfinite(sel.fps)) throw AmcError(name + ": fps must be finite and > 0");
  std::optional<io::Input> opened;
  try {
    opened.emplace(file, io::kDataFileCap, "the AMC file");
  } catch (const io::InputError& e) {
    throw AmcError(e.what());
  }
  io::Input& in = *opened;

  const EulerConvention xyz_static{{Axis::X, Axis::Y, Axis::Z}, AxesFrame::Static};
  std::vector<Waypoint> out;
  std::string line;
  std::size_t line_no = 0;
  std::size_t frame = 0;  // 0-based index of the current frame
  bool in_frame = false;
  bool found_bone = true;  // of the previous frame
  std::size_t frame_line = 0;
  bool take = false;
  while (in.getline(line)) {
    ++line_no;
    std::string_view tok[8];
    const std::size_t n = split(line, tok, 8);
    if (n == 0 || tok[0].front() == '#' || tok[0].front() == ':') continue;
    const std::string where = name + ":" + std::to_string(line_no);
    if (n == 1 && is_frame_number(tok[0])) {
      if (in_frame && take && !found_bone) {
        throw AmcError(name + ":" + std::to_string(frame_line) + ": frame has no bone '" + sel.bone + "'");
      }
      if (in_frame) ++frame;
      in_frame = true;
      frame_line = line_no;
      take = frame >= sel.first && (frame - sel.first) % sel.every == 0 && (sel.count == 0 || out.size() < sel.count);
      found_bone = false;
      continue;
    }
    if (!in_frame) throw AmcError(where + ": expected a frame number before bone data");
    if (!take || tok[0] != sel.bone) continue;
    found_bone = true;
    const bool root = sel.bone == "root";
    const std::size_t expected = root ? 7 : 4;
    if (n != expected) {
      throw AmcError(where + ": bone '" + sel.bone + "' has " + std::to_string(n - 1) + " values, expected " +
                     std::to_string(expected - 1) + (root ? " (tx ty tz rx ry rz)" : " (rx ry rz)"));
    }
    const std::size_t k = root ? 4 : 1;
    const double deg = std::numbers::pi / 180.0;
    const Eigen::Vector3d a(number(tok[k], where) * deg, number(tok[k + 1], where) * deg,
                            number(tok[k + 2], where) * deg);
    Waypoint w;
    w.t = static_cast<double>(frame - sel.first) / sel.fps;
    w.q = from_euler(a, xyz_static);
    w.origin = where;
    out.push_back(std::move(w));
  }
  try {
    in.check();
  } catch (const io::InputError& e) {
    throw AmcError(e.what());
  }
  if (in_frame && take && !found_bone) {
    throw AmcError(name + ":" + std::to_string(frame_line) + ": frame has no bone '" + sel.bone + "'");
  }
  if (out.size() < 2) {
    throw AmcError(name + ": the selection gives " + std::to_string(out.size()) +
                   " waypoints (expected at least 2; check first, every and the bone name)");
  }
  return out;
}

}  // namespace rotrax
