// The plans of `plan,FILE` lines (issue 14), prepared off the real-time path: the reader's thread
// loads, plans and checks each file (which allocates and may take long) into a slot, and the line
// reaches the loop carrying only the slot's index. Slots are filled once and kept to the end of
// the run, so the loop never frees anything; a run takes at most kMaxPlans plan lines (further
// ones are refused and counted). Thread use: load() on one thread (the reader), get() on another
// (the loop) after the line that names the slot went through the queue (its release/acquire orders
// the slot's contents); counts() after the reader has stopped. Each slot keeps the plan as a
// SamplerSource, so its certified rate bounds (segment tree) are found on the reader's thread too.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "rotrax/control/sampler_source.hpp"

namespace rotrax::stream {

struct PlanCounts {
  std::uint64_t loaded = 0;  // plan lines whose file was planned and checked
  std::uint64_t failed = 0;  // refused: the file could not be loaded, planned or checked, or no slot left
  std::string first_error;   // why the first refused one was refused (a short, escaped message)
};

class PlanStore {
 public:
  static constexpr std::size_t kMaxPlans = 16;
  // Loads, plans and checks one file; throws std::exception with a message naming what is wrong.
  using Loader = std::function<Sampler(const std::string& path)>;

  explicit PlanStore(Loader loader) : loader_(std::move(loader)) {}
  PlanStore(const PlanStore&) = delete;
  PlanStore& operator=(const PlanStore&) = delete;

  // The slot of the planned file, or -1 when it was refused (counted, first reason kept).
  [[nodiscard]] int load(std::string_view path) noexcept;
  // The plan in `slot`, or nullptr for an index that was not filled. No allocation.
  [[nodiscard]] const SamplerSource* get(int slot) const noexcept;
  [[nodiscard]] const PlanCounts& counts() const noexcept { return counts_; }

 private:
  void refuse(std::string_view path, std::string_view why) noexcept;

  Loader loader_;
  std::array<std::unique_ptr<SamplerSource>, kMaxPlans> slots_{};
  std::atomic<std::size_t> filled_{0};
  PlanCounts counts_;
};

}  // namespace rotrax::stream
