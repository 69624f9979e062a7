// `rotrax convert`: rows of orientations from stdin, converted row by row to CSV on stdout.
// All input is validated before any row is written (a bad row gives exit status 2 and no output),
// in bounded memory: the rows are kept in memory up to 4 MiB, then spooled to an unnamed
// temporary file (std::tmpfile, in TMPDIR) and copied out once the whole input has been read.
// Standard input is read with a cap (rotrax/io/input.hpp); one that cannot be read (closed,
// write-only, a directory) and a row whose conversion is not finite are exit 2; a failed write of
// the output (/dev/full) is exit 1.
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "output_file.hpp"
#include "rotrax/io/input.hpp"
#include "rotrax/math/euler.hpp"
#include "rotrax/math/rotation.hpp"
#include "text_io.hpp"

namespace rotrax::app {

namespace {

enum class Kind { Quat, Matrix, Rotvec, AxisAngle, Euler };

struct Format {
  Kind kind = Kind::Quat;
  EulerConvention euler;  // for Kind::Euler
};

constexpr double max_matrix_error = 1e-6;  // largest accepted deviation from a rotation

std::optional<Format> parse_format(const std::string& text) {
  if (text == "quat") {
    return Format{Kind::Quat, {}};
  }
  if (text == "matrix") {
    return Format{Kind::Matrix, {}};
  }
  if (text == "rotvec") {
    return Format{Kind::Rotvec, {}};
  }
  if (text == "axis-angle") {
    return Format{Kind::AxisAngle, {}};
  }
  if (text.starts_with("euler:")) {
    if (const std::optional<EulerConvention> c = EulerConvention::parse(text.substr(6))) {
      return Format{Kind::Euler, *c};
    }
  }
  return std::nullopt;
}

std::string check_format(const std::string& text) {
  if (parse_format(text)) {
    return {};
  }
  if (text.starts_with("euler:")) {
    return "unknown Euler sequence '" + text.substr(6) +
           "' (expected one of the 12 sequences xyx xyz xzx xzy yxy yxz yzx yzy zxy zxz zyx zyz, "
           "lowercase for static axes, uppercase for rotating axes, e.g. euler:xyz or euler:ZYZ)";
  }
  return "unknown format '" + text + "' (expected quat, matrix, rotvec, axis-angle or euler:SEQ)";
}

std::size_t value_count(Kind k) {
  switch (k) {
    case Kind::Matrix: return 9;
    case Kind::Rotvec:
    case Kind::Euler: return 3;
    default: return 4;
  }
}

const char* value_names(Kind k) {
  switch (k) {
    case Kind::Quat: return "4 values (w,x,y,z)";
    case Kind::Matrix: return "9 values (a rotation matrix, row-major)";
    case Kind::Rotvec: return "3 values (rotation vector x,y,z [rad])";
    case Kind::AxisAngle: return "4 values (axis x,y,z and angle)";
    default: return "3 values (Euler angles a1,a2,a3)";
  }
}

// One input row -> unit quaternion; throws TextError naming the row and column.
Eigen::Quaterniond read_rotation(const RowReader& row, const Format& f, double angle_unit) {
  const std::vector<double> v = row.numbers(value_count(f.kind), value_names(f.kind));
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  switch (f.kind) {
    case Kind::Quat: {
      const double n = std::hypot(std::hypot(v[0], v[1]), std::hypot(v[2], v[3]));
      if (!(n > 0.0) || !std::isfinite(n)) {
        row.fail(0, "not a rotation: the quaternion has norm " + format_double(n));
      }
      q = Eigen::Quaterniond(v[0] / n, v[1] / n, v[2] / n, v[3] / n);
      break;
    }
    case Kind::Matrix: {
      const Eigen::Matrix3d r = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(v.data());
      const double err = rotation_matrix_error(r);
      if (!(err <= max_matrix_error)) {
        row.fail(0, "not a rotation matrix: max(|R^T R - I|, |det R - 1|) = " + format_double(err) + " exceeds 1e-06");
      }
      q = from_matrix(r);
      break;
    }
    case Kind::Rotvec: q = from_rotvec(Eigen::Vector3d(v[0], v[1], v[2])); break;
    case Kind::AxisAngle: {
      const Eigen::Vector3d axis(v[0], v[1], v[2]);
      if (!(axis.norm() > 0.0)) {
        row.fail(0, "not a rotation: the axis is the zero vector");
      }
      q = from_axis_angle(AxisAngle{axis, v[3] * angle_unit});
      break;
    }
    case Kind::Euler: q = from_euler(Eigen::Vector3d(v[0], v[1], v[2]) * angle_unit, f.euler); break;
  }
  if (!q.coeffs().allFinite()) {
    row.fail(0, "values too large to form a rotation");
  }
  return q;
}

std::vector<double> write_rotation(const Eigen::Quaterniond& q, const Format& f, double angle_unit) {
  switch (f.kind) {
    case Kind::Quat: {
      const Eigen::Quaterniond c = canonical(q);
      return {c.w(), c.x(), c.y(), c.z()};
    }
    case Kind::Matrix: {
      const Eigen::Matrix3d r = to_matrix(q);
      return {r(0, 0), r(0, 1), r(0, 2), r(1, 0), r(1, 1), r(1, 2), r(2, 0), r(2, 1), r(2, 2)};
    }
    case Kind::Rotvec: {
      const Eigen::Vector3d v = to_rotvec(q);
      return {v.x(), v.y(), v.z()};
    }
    case Kind::AxisAngle: {
      const AxisAngle aa = to_axis_angle(q);
      return {aa.axis.x(), aa.axis.y(), aa.axis.z(), aa.angle / angle_unit};
    }
    default: {
      const Eigen::Vector3d a = to_euler(q, f.euler).angles / angle_unit;
      return {a.x(), a.y(), a.z()};
    }
  }
}

// Output kept in memory up to kMemory bytes, then in an unnamed temporary file.
class Spool {
 public:
  static constexpr std::size_t kMemory = 4u << 20;
  Spool() = default;
  Spool(const Spool&) = delete;
  Spool& operator=(const Spool&) = delete;
  ~Spool() {
    if (file_ != nullptr) std::fclose(file_);
  }
  void append(const std::string& text) {
    buffer_ += text;
    if (buffer_.size() >= kMemory) spill();
  }
  // Writes everything to `out`; throws std::runtime_error when the temporary file fails.
  void copy_to(OutputFile& out) {
    if (file_ != nullptr) {
      spill();
      if (std::fflush(file_) != 0 || std::fseek(file_, 0, SEEK_SET) != 0) fail("rewinding");
      char chunk[1 << 16];
      std::size_t n = 0;
      while ((n = std::fread(chunk, 1, sizeof chunk, file_)) > 0) out.write(std::string_view(chunk, n));
      if (std::ferror(file_) != 0) fail("reading");
    }
    out.write(buffer_);
  }

 private:
  [[noreturn]] static void fail(const char* what) {
    throw std::runtime_error(std::string("the temporary file of the output: ") + what +
                             " failed: " + std::strerror(errno));
  }
  void spill() {
    if (file_ == nullptr && (file_ = std::tmpfile()) == nullptr) fail("creating");
    if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) fail("writing");
    buffer_.clear();
  }
  std::string buffer_;
  std::FILE* file_ = nullptr;
};

struct Options {
  std::string from;
  std::string to;
  bool degrees = false;
};

int run_convert(const Options& opt, std::ostream& err) {
  const Format from = *parse_format(opt.from);
  const Format to = *parse_format(opt.to);
  const double angle_unit = opt.degrees ? std::numbers::pi / 180.0 : 1.0;  // [rad] per input unit
  Spool spool;
  std::optional<OutputFile> out;
  try {
    out.emplace(OutputFile::standard_output());
    io::Input in = io::Input::standard_input(io::kStdinCap);
    RowReader rows(in);
    std::string line;
    while (rows.next()) {
      const auto values = write_rotation(read_rotation(rows, from, angle_unit), to, angle_unit);
      for (const double v : values) {
        if (!std::isfinite(v)) rows.fail(0, "the conversion of this row is not finite (" + format_double(v) + ")");
      }
      line = format_row(values);
      line += '\n';
      spool.append(line);
    }
  } catch (const std::exception& e) {  // TextError, io::InputError, OutputPathError
    err << "rotrax convert: " << e.what() << '\n';
    return 2;
  }
  try {
    spool.copy_to(*out);
    out->commit();
  } catch (const std::exception& e) {  // OutputWriteError, the spool's temporary file
    err << "rotrax convert: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

}  // namespace

void add_convert_command(CLI::App& app, int& exit_code) {
  CLI::App* cmd = app.add_subcommand(
      "convert",
      "Convert rotations read from stdin, one per row, to CSV on stdout (17 significant digits).\n"
      "Input rows: values separated by commas and/or white space; '#' starts a comment; blank lines\n"
      "are skipped. Formats F, T:\n"
      "  quat        w,x,y,z (any non-zero norm on input; unit with w >= 0 on output)\n"
      "  matrix      9 values, row-major, acting on column vectors (a rotation within 1e-6)\n"
      "  rotvec      x,y,z: axis times angle [rad] (always radians; output angle in [0, pi])\n"
      "  axis-angle  x,y,z,angle (any non-zero axis on input; unit axis, angle in [0, pi] on output)\n"
      "  euler:SEQ   a1,a2,a3 in scipy's convention: SEQ lowercase = static axes (euler:xyz:\n"
      "              R = Rz(a3) Ry(a2) Rx(a1)), uppercase = rotating axes (euler:ZYX:\n"
      "              R = Rz(a1) Ry(a2) Rx(a3)); output a1, a3 in [-pi, pi], a2 in [-pi/2, pi/2]\n"
      "              (three different axes) or [0, pi] (first axis = third); at gimbal lock a3 = 0.\n"
      "A bad row stops the run with exit status 2 and a message naming its line and column;\n"
      "no rows are written then.");
  auto opt = std::make_shared<Options>();
  const CLI::Validator format_check(check_format, "FORMAT", "format");
  cmd->add_option("--from", opt->from, "input format: quat | matrix | rotvec | axis-angle | euler:SEQ")
      ->required()
      ->check(format_check);
  cmd->add_option("--to", opt->to, "output format: quat | matrix | rotvec | axis-angle | euler:SEQ")
      ->required()
      ->check(format_check);
  cmd->add_flag("--degrees", opt->degrees,
                "Euler angles and the axis-angle angle are in degrees, on input and on output "
                "(rotation vectors and quaternions are unaffected)");
  cmd->callback([opt, &exit_code] { exit_code = run_convert(*opt, std::cerr); });
}

}  // namespace rotrax::app
