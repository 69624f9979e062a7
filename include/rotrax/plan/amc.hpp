// CMU AMC motion files as a waypoint source: one bone's orientation every N frames, in the
// lecture's convention (degrees, R = Rz(rz) Ry(ry) Rx(rx), i.e. "xyz" static axes).
#pragma once

#include <cstddef>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "rotrax/plan/plan.hpp"

namespace rotrax {

// A malformed AMC file or a selection it cannot satisfy; what() starts with "file:line: ".
class AmcError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AmcSelection {
  std::string bone = "root";  // the root's last three values are rx ry rz; other bones need 3 values
  std::size_t every = 1;      // take every N-th frame
  double fps = 120.0;         // [Hz] capture rate: t = (frame - first) / fps
  std::size_t first = 0;      // 0-based index of the first frame taken
  std::size_t count = 0;      // at most this many waypoints; 0 = to the end of the file
};

// Waypoints with t [s] from 0, origin "file:line" of each frame's bone line. Throws AmcError.
[[nodiscard]] std::vector<Waypoint> read_amc_waypoints(const std::filesystem::path& file,
                                                       const AmcSelection& selection);

}  // namespace rotrax
