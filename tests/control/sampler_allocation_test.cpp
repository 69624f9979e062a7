// Sampling allocates nothing: this binary replaces the global operator new and counts calls
// while every tick of a Bezier and a slerp trajectory is sampled with Euler angles and joints.
#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "reference_data.hpp"
#include "rotrax/control/sampler.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return ::operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return ::operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace rotrax {
namespace {

TEST(SamplerAllocation, sampling_every_tick_allocates_nothing) {
  const auto q = test::reference_waypoints(2);
  std::vector<double> t(q.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = 0.5 * static_cast<double>(i);
  Mount m;
  m.joints.push_back({"pan", Axis::Z, -1e3, 1e3, 0.0, 1.0, 0.0});
  m.joints.push_back({"tilt", Axis::Y, -1e3, 1e3, 0.0, -1.0, 0.1});
  for (Method method : {Method::bezier, Method::slerp, Method::c2}) {
    const Trajectory tr(method, q, t, method == Method::c2 ? Ends::rest : Ends::lecture);
    const Sampler s(tr, SamplerOptions{1000.0, EulerConvention{}, m});
    Setpoint prev = s.tick(0, nullptr);
    double sum = 0.0;
    const std::size_t before = g_allocations.load();
    for (std::size_t k = 1; k < s.tick_count(); ++k) {
      const Setpoint sp = s.tick(k, &prev);
      sum += sp.joint_pos[0] + sp.euler[0] + sp.alpha[0] + sp.jerk[0];
      prev = sp;
    }
    for (double x = -0.1; x < tr.duration() + 0.1; x += 0.0137) sum += s.at(x, nullptr).q.w() + tr.orientation(x).w();
    const std::size_t after = g_allocations.load();
    EXPECT_EQ(after - before, 0u);
    EXPECT_TRUE(std::isfinite(sum));
  }
  // The counter works: a vector allocates.
  const std::size_t before = g_allocations.load();
  std::vector<int> v(10);
  EXPECT_GT(g_allocations.load(), before);
  EXPECT_EQ(v.size(), 10u);
}

}  // namespace
}  // namespace rotrax
