// Plans of `plan,FILE` lines, loaded on the reader's thread (rotrax/stream/plan_store.hpp).
#include "rotrax/stream/plan_store.hpp"

#include <exception>

#include "rotrax/io/input.hpp"

namespace rotrax::stream {

void PlanStore::refuse(std::string_view path, std::string_view why) noexcept {
  ++counts_.failed;
  if (counts_.failed > 1) return;
  try {
    counts_.first_error = "plan," + io::excerpt(path) + ": " + io::escape(why, 400);
  } catch (...) {
    // Out of memory while keeping the reason: the count stays.
  }
}

int PlanStore::load(std::string_view path) noexcept {
  const std::size_t n = filled_.load(std::memory_order_relaxed);
  if (n >= kMaxPlans) {
    static_assert(kMaxPlans == 16, "the message below names the bound");
    refuse(path, "a run takes at most 16 plan lines (PlanStore::kMaxPlans)");
    return -1;
  }
  try {
    slots_[n] = std::make_unique<SamplerSource>(loader_(std::string(path)));
  } catch (const std::exception& e) {
    refuse(path, e.what());
    return -1;
  } catch (...) {
    refuse(path, "unknown error");
    return -1;
  }
  filled_.store(n + 1, std::memory_order_release);
  ++counts_.loaded;
  return static_cast<int>(n);
}

const SamplerSource* PlanStore::get(int slot) const noexcept {
  if (slot < 0 || static_cast<std::size_t>(slot) >= filled_.load(std::memory_order_acquire)) return nullptr;
  return slots_[static_cast<std::size_t>(slot)].get();
}

}  // namespace rotrax::stream
