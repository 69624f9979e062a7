// Two doubles computed side by side, for kernels with two independent evaluations of the same
// formula (two slerps of one De Casteljau level, the sine and cosine polynomials of one argument).
// With GCC and Clang, Pair is their vector extension: one SSE2 register on x86-64 (SSE2 is part of
// the x86-64 baseline, so no -march is needed) and plain scalar code on a target without such
// registers. Any other compiler, or ROTRAX_SCALAR_PAIR, selects a struct of two doubles with the
// same operations (the portable fallback; tests/plan/CMakeLists.txt builds the De Casteljau test
// with it too). Every operation is lane by lane, IEEE double, in the order written, in both.
#pragma once

#include <cmath>

#if (defined(__GNUC__) || defined(__clang__)) && !defined(ROTRAX_SCALAR_PAIR)
#define ROTRAX_PAIR_IS_VECTOR 1
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#else
#define ROTRAX_PAIR_IS_VECTOR 0
#endif

namespace rotrax::simd {

#if ROTRAX_PAIR_IS_VECTOR

inline namespace vector_pair {

using Pair = double __attribute__((vector_size(16)));

[[gnu::always_inline]] inline Pair sqrt(Pair x) noexcept {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return Pair{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

}  // namespace vector_pair

#else

inline namespace scalar_pair {

struct Pair {
  double v[2];
  constexpr double operator[](int i) const noexcept { return v[i]; }
  constexpr double& operator[](int i) noexcept { return v[i]; }
};
constexpr Pair operator+(Pair a, Pair b) noexcept { return {{a.v[0] + b.v[0], a.v[1] + b.v[1]}}; }
constexpr Pair operator-(Pair a, Pair b) noexcept { return {{a.v[0] - b.v[0], a.v[1] - b.v[1]}}; }
constexpr Pair operator*(Pair a, Pair b) noexcept { return {{a.v[0] * b.v[0], a.v[1] * b.v[1]}}; }
constexpr Pair operator/(Pair a, Pair b) noexcept { return {{a.v[0] / b.v[0], a.v[1] / b.v[1]}}; }
constexpr Pair operator-(Pair a) noexcept { return {{-a.v[0], -a.v[1]}}; }
constexpr Pair operator+(double k, Pair a) noexcept { return {{k + a.v[0], k + a.v[1]}}; }
constexpr Pair operator+(Pair a, double k) noexcept { return {{a.v[0] + k, a.v[1] + k}}; }
constexpr Pair operator-(double k, Pair a) noexcept { return {{k - a.v[0], k - a.v[1]}}; }
constexpr Pair operator-(Pair a, double k) noexcept { return {{a.v[0] - k, a.v[1] - k}}; }
constexpr Pair operator*(double k, Pair a) noexcept { return {{k * a.v[0], k * a.v[1]}}; }
constexpr Pair operator*(Pair a, double k) noexcept { return {{a.v[0] * k, a.v[1] * k}}; }
inline Pair sqrt(Pair x) noexcept { return {{std::sqrt(x.v[0]), std::sqrt(x.v[1])}}; }

}  // namespace scalar_pair

#endif

// {a, b}.
[[gnu::always_inline]] constexpr Pair pair(double a, double b) noexcept { return Pair{a, b}; }

}  // namespace rotrax::simd
