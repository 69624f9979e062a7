#include "backend_registry.hpp"

#include "rotrax/config/job.hpp"

namespace rotrax::config {

BackendFactory parse_backend(const YAML::Node& backend, const std::string& file) {
  const auto mark = backend.Mark();
  throw ConfigError(file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1) +
                    ": no backend types are built yet");
}

}  // namespace rotrax::config
