// CLI tests of `rotrax convert`: it runs the built binary with files as stdin/stdout/stderr.
// Expected values come from scipy's rows in tests/data/euler24.csv and closed forms written here.
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "../math/test_support.hpp"
#include "../support/cli.hpp"

namespace {

using rotrax::test::Result;
using rotrax::test::run_rotrax;
using rotrax::test::slurp;

constexpr double pi = std::numbers::pi;

Result convert(const std::string& args, const std::string& input) {
  const std::filesystem::path dir =
      std::filesystem::path(::testing::TempDir()) / ("rotrax_convert_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  { std::ofstream(dir / "in.txt") << input; }
  return run_rotrax("convert " + args, dir, dir / "in.txt");
}

std::vector<std::vector<double>> parse_csv(const std::string& text) {
  std::vector<std::vector<double>> rows;
  std::stringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    std::string cell;
    while (std::getline(cells, cell, ',')) {
      row.push_back(std::stod(cell));
    }
    rows.push_back(row);
  }
  return rows;
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    m = std::max(m, std::abs(a[i] - b[i]));
  }
  return m;
}

std::vector<double> negated(std::vector<double> v) {
  for (double& x : v) {
    x = -x;
  }
  return v;
}

// Groups of euler24.csv rows by convention name.
struct Group {
  std::string in_quat, in_angles, in_matrix;
  std::vector<std::vector<double>> quats, backs, matrices;
  std::vector<bool> compare_angles;
};

std::map<std::string, Group> reference_groups() {
  const rotrax::test::CsvTable t(rotrax::test::data_path("euler24.csv"));
  std::map<std::string, Group> groups;
  const auto cell = [&](std::size_t i, const char* c) { return t.text(i, c); };
  for (std::size_t i = 0; i < t.size(); ++i) {
    Group& g = groups[t.text(i, "convention")];
    g.in_quat += cell(i, "qw") + "," + cell(i, "qx") + "," + cell(i, "qy") + "," + cell(i, "qz") + "\n";
    g.in_angles += cell(i, "a1") + " " + cell(i, "a2") + " " + cell(i, "a3") + "\n";
    std::vector<double> m;
    for (const char* c : {"r00", "r01", "r02", "r10", "r11", "r12", "r20", "r21", "r22"}) {
      g.in_matrix += std::string(cell(i, c)) + (std::string(c) == "r22" ? "\n" : ", ");
      m.push_back(t.number(i, c));
    }
    g.matrices.push_back(m);
    g.quats.push_back({t.number(i, "qw"), t.number(i, "qx"), t.number(i, "qy"), t.number(i, "qz")});
    g.backs.push_back({t.number(i, "back1"), t.number(i, "back2"), t.number(i, "back3")});
    g.compare_angles.push_back(t.text(i, "case") == "random" || t.text(i, "case") == "wide");
  }
  return groups;
}

TEST(Convert, quaternions_to_euler_agree_with_scipy_for_all_24_conventions) {
  const auto groups = reference_groups();
  ASSERT_EQ(groups.size(), 24U);
  for (const auto& [name, g] : groups) {
    SCOPED_TRACE(name);
    const Result r = convert("--from quat --to euler:" + name, g.in_quat);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto rows = parse_csv(r.out);
    ASSERT_EQ(rows.size(), g.backs.size());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      if (g.compare_angles[i]) {
        EXPECT_LT(max_abs_diff(rows[i], g.backs[i]), 1e-12) << "row " << i + 1;
      }
    }
  }
}

TEST(Convert, euler_to_quaternion_and_matrix_agree_with_scipy) {
  const auto groups = reference_groups();
  for (const auto& [name, g] : groups) {
    SCOPED_TRACE(name);
    const Result rq = convert("--from euler:" + name + " --to quat", g.in_angles);
    ASSERT_EQ(rq.status, 0) << rq.err;
    const auto quats = parse_csv(rq.out);
    ASSERT_EQ(quats.size(), g.quats.size());
    for (std::size_t i = 0; i < quats.size(); ++i) {
      EXPECT_GE(quats[i][0], 0.0);
      EXPECT_LT(std::min(max_abs_diff(quats[i], g.quats[i]), max_abs_diff(quats[i], negated(g.quats[i]))), 2e-15);
    }
    const Result rm = convert("--from euler:" + name + " --to matrix", g.in_angles);
    ASSERT_EQ(rm.status, 0) << rm.err;
    const auto mats = parse_csv(rm.out);
    ASSERT_EQ(mats.size(), g.matrices.size());
    for (std::size_t i = 0; i < mats.size(); ++i) {
      EXPECT_LT(max_abs_diff(mats[i], g.matrices[i]), 2e-15);
    }
  }
}

TEST(Convert, matrix_to_quaternion_agrees_with_scipy) {
  const auto groups = reference_groups();
  const Group& g = groups.at("zyz");
  const Result r = convert("--from matrix --to quat", g.in_matrix);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto quats = parse_csv(r.out);
  ASSERT_EQ(quats.size(), g.quats.size());
  for (std::size_t i = 0; i < quats.size(); ++i) {
    EXPECT_LT(std::min(max_abs_diff(quats[i], g.quats[i]), max_abs_diff(quats[i], negated(g.quats[i]))), 2e-15);
  }
}

TEST(Convert, output_has_17_significant_digits_and_w_non_negative) {
  const Result r = convert("--from quat --to quat", "-0.1 0.2 -0.3 0.9273618495495704\n");
  ASSERT_EQ(r.status, 0) << r.err;
  // 0.1^2 + 0.2^2 + 0.3^2 + 0.9273618495495704^2 = 1 to within 1e-16, so the input comes back,
  // negated to w >= 0, in %.17g form.
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 1U);
  EXPECT_LT(max_abs_diff(rows[0], {0.1, -0.2, 0.3, -0.9273618495495704}), 2e-16);
  EXPECT_EQ(r.out.substr(0, r.out.find(',')), "0.10000000000000001");
}

TEST(Convert, degrees_apply_to_euler_angles_and_the_axis_angle_angle) {
  const double h = std::sqrt(0.5);
  Result r = convert("--from euler:xyz --to quat --degrees", "90 0 0\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(max_abs_diff(parse_csv(r.out).at(0), {h, h, 0, 0}), 2e-16);

  r = convert("--from axis-angle --to quat --degrees", "0 0 2 180\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(max_abs_diff(parse_csv(r.out).at(0), {0, 0, 0, 1}), 2e-16);

  r = convert("--from quat --to axis-angle --degrees", "0.86602540378443865 0 0.5 0\n");  // 60 deg about y
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(max_abs_diff(parse_csv(r.out).at(0), {0, 1, 0, 60}), 1e-13);

  r = convert("--from rotvec --to euler:ZYX --degrees", "0 0 1.5707963267948966\n");  // rotvec stays [rad]
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(max_abs_diff(parse_csv(r.out).at(0), {90, 0, 0}), 1e-13);
}

TEST(Convert, rotvec_and_axis_angle_outputs_take_the_shortest_arc) {
  Result r = convert("--from quat --to rotvec", "0 1 0 0\n0.6 0 0.8 0\n-0.6 0 -0.8 0\n1 0 0 0\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto rows = parse_csv(r.out);
  ASSERT_EQ(rows.size(), 4U);
  const double angle = 2 * std::atan2(0.8, 0.6);
  EXPECT_LT(max_abs_diff(rows[0], {pi, 0, 0}), 1e-15);
  EXPECT_LT(max_abs_diff(rows[1], {0, angle, 0}), 1e-15);
  EXPECT_LT(max_abs_diff(rows[2], {0, angle, 0}), 1e-15);
  EXPECT_LT(max_abs_diff(rows[3], {0, 0, 0}), 0.0 + 1e-300);
  r = convert("--from rotvec --to axis-angle", "0 0 0\n0 -4 0\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto aa = parse_csv(r.out);
  EXPECT_LT(max_abs_diff(aa.at(0), {1, 0, 0, 0}), 1e-300);
  EXPECT_LT(max_abs_diff(aa.at(1), {0, 1, 0, 2 * pi - 4}), 1e-15);
}

TEST(Convert, accepts_commas_white_space_comments_and_blank_lines) {
  const Result r =
      convert("--from quat --to quat", "# w x y z\n\n1,0,0,0\n  1 0\t0 0  # identity\n1 , 0 ,0, 0\r\n\n   # end\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out, "1,0,0,0\n1,0,0,0\n1,0,0,0\n");
  EXPECT_EQ(r.err, "");
}

TEST(Convert, accepts_a_matrix_within_1e_6_of_a_rotation) {
  const Result r = convert("--from matrix --to quat", "1.0000004 0 0  0 1 0  0 0 1\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_LT(max_abs_diff(parse_csv(r.out).at(0), {1, 0, 0, 0}), 1e-6);
}

struct BadCase {
  const char* name;
  const char* args;
  const char* input;
  const char* where;  // "<stdin>:line:column:" expected in the message, or a word for argument errors
};

class ConvertBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ConvertBadInput, exits_2_names_the_position_and_writes_no_rows) {
  const BadCase& c = GetParam();
  const Result r = convert(c.args, c.input);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find(c.where), std::string::npos) << r.err;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ConvertBadInput,
    ::testing::Values(
        BadCase{"non_number", "--from quat --to matrix", "1 0 0 0\n\n1 0 abc 0\n",
                "<stdin>:3:5: expected a finite number, got 'abc'"},
        BadCase{"nan", "--from quat --to matrix", "1,0,0,0\nnan,0,0,0\n", "<stdin>:2:1: expected a finite number"},
        BadCase{"too_few", "--from quat --to matrix", "1 0 0 0\n1 0 0\n",
                "<stdin>:2:6: expected 4 values (w,x,y,z), got 3"},
        BadCase{"too_many", "--from euler:xyz --to quat", "0 0 0 0\n", "<stdin>:1:7: expected 3 values"},
        BadCase{"zero_quaternion", "--from quat --to euler:ZYX", "# c\n0 0 0 0\n", "<stdin>:2:1: not a rotation"},
        BadCase{"scaled_matrix", "--from matrix --to quat", "1 0 0 0 1 0 0 0 1\n1.01 0 0 0 1 0 0 0 1\n",
                "<stdin>:2:1: not a rotation matrix"},
        BadCase{"reflection", "--from matrix --to quat", "1 0 0 0 1 0 0 0 -1\n", "<stdin>:1:1: not a rotation matrix"},
        BadCase{"zero_axis", "--from axis-angle --to quat", "0 0 0 1\n", "<stdin>:1:1: not a rotation"},
        BadCase{"empty_field", "--from rotvec --to quat", "1,,2,3\n", "<stdin>:1:3: empty field"},
        BadCase{"huge_rotvec", "--from rotvec --to quat", "1e300 1e300 1e300\n", "<stdin>:1:1:"},
        BadCase{"unknown_sequence", "--from quat --to euler:xyy", "1 0 0 0\n", "unknown Euler sequence 'xyy'"},
        BadCase{"mixed_case_sequence", "--from euler:xYz --to quat", "0 0 0\n", "unknown Euler sequence 'xYz'"},
        BadCase{"unknown_format", "--from quaternion --to quat", "1 0 0 0\n", "unknown format 'quaternion'"},
        BadCase{"missing_to", "--from quat", "1 0 0 0\n", "--to"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

}  // namespace
