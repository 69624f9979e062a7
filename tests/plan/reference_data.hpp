// Reads the reference CSV files of tests/data (header row, comma-separated) for the plan tests.
#pragma once

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace rotrax::test {

// One CSV file as rows of named text fields.
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;

  [[nodiscard]] std::size_t column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return i;
    }
    throw std::runtime_error("no column " + name);
  }
  [[nodiscard]] double number(std::size_t row, const std::string& name) const {
    return std::stod(rows.at(row).at(column(name)));
  }
  [[nodiscard]] bool empty_field(std::size_t row, const std::string& name) const {
    return rows.at(row).at(column(name)).empty();
  }
  // Quaternion from columns <prefix>w, <prefix>x, <prefix>y, <prefix>z.
  [[nodiscard]] Eigen::Quaterniond quaternion(std::size_t row, const std::string& prefix) const {
    return Eigen::Quaterniond(number(row, prefix + "w"), number(row, prefix + "x"), number(row, prefix + "y"),
                              number(row, prefix + "z"));
  }
};

inline std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

inline CsvTable read_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  CsvTable t;
  std::string line;
  std::getline(in, line);
  if (!line.empty() && line.back() == '\r') line.pop_back();
  t.header = split_csv(line);
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) t.rows.push_back(split_csv(line));
  }
  return t;
}

inline std::string data_path(const std::string& name) { return std::string(ROTRAX_TEST_DATA_DIR) + "/" + name; }

// Waypoints of one sequence of spline_bezier_waypoints.csv, in file order (signs as given).
inline std::vector<Eigen::Quaterniond> reference_waypoints(int seq) {
  const CsvTable t = read_csv(data_path("spline_bezier_waypoints.csv"));
  std::vector<Eigen::Quaterniond> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (static_cast<int>(t.number(r, "seq")) == seq) out.push_back(t.quaternion(r, "q"));
  }
  return out;
}

// |q . ref| close to 1 means the same rotation; returns the distance of the closer sign.
inline double sign_free_distance(const Eigen::Quaterniond& q, const Eigen::Quaterniond& ref) {
  return std::min((q.coeffs() - ref.coeffs()).norm(), (q.coeffs() + ref.coeffs()).norm());
}

}  // namespace rotrax::test
