// The planner's Sampler as the control loop's SetpointSource.
#pragma once

#include "rotrax/control/loop.hpp"
#include "rotrax/control/sampler.hpp"

namespace rotrax {

class SamplerSource final : public SetpointSource {
 public:
  explicit SamplerSource(const Sampler& sampler) noexcept : sampler_(sampler) {}  // keeps a reference
  [[nodiscard]] double duration() const noexcept override { return sampler_.tick_time(sampler_.tick_count() - 1); }
  [[nodiscard]] Setpoint at(double t, const Setpoint* previous) const noexcept override {
    return sampler_.at(t, previous);
  }

 private:
  const Sampler& sampler_;
};

}  // namespace rotrax
