// Two doubles computed side by side, for kernels with two independent evaluations of the same
// formula (two slerps of one De Casteljau level, the sine and cosine polynomials of one argument).
// With GCC and Clang, Pair is their vector extension: one SSE2 register on x86-64 (SSE2 is part of
// the x86-64 baseline, so no -march is needed) and plain scalar code on a target without such
// registers. Any other compiler, or ROTRAX_SCALAR_PAIR, selects a struct of two doubles with the
// same operations (the portable fallback; tests/plan/CMakeLists.txt builds the De Casteljau test
// with it too). Every operation is lane by lane, IEEE double, in the order written, in both.
// Mask is a lane-by-lane truth value (less, less_equal, signbit) for select (m ? a : b without a
// branch, for kernels whose branch per call is unpredictable) and all.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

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
// A lane-by-lane truth value: all bits set (true) or clear (false) per lane, as the compiler's
// vector comparisons give it.
using Mask = decltype(Pair{} < Pair{});

[[gnu::always_inline]] inline Pair sqrt(Pair x) noexcept {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return Pair{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

[[gnu::always_inline]] inline Mask less(Pair a, Pair b) noexcept { return a < b; }
[[gnu::always_inline]] inline Mask less_equal(Pair a, Pair b) noexcept { return a <= b; }
// m ? a : b per lane (by bits: no branch).
[[gnu::always_inline]] inline Pair select(Mask m, Pair a, Pair b) noexcept {
  return std::bit_cast<Pair>((m & std::bit_cast<Mask>(a)) | (~m & std::bit_cast<Mask>(b)));
}
// The sign bit per lane (true for -0.0 and negative NaN too, as std::signbit).
[[gnu::always_inline]] inline Mask signbit(Pair x) noexcept { return std::bit_cast<Mask>(x) < Mask{0, 0}; }
// |x| and std::copysign(mag, sign) per lane (by the sign bit, as std::abs and std::copysign).
[[gnu::always_inline]] inline Pair abs(Pair x) noexcept {
  constexpr auto kMagnitude = static_cast<std::int64_t>(0x7fffffffffffffffULL);
  return std::bit_cast<Pair>(std::bit_cast<Mask>(x) & Mask{kMagnitude, kMagnitude});
}
[[gnu::always_inline]] inline Pair copysign(Pair mag, Pair sign) noexcept {
  constexpr auto kSign = static_cast<std::int64_t>(0x8000000000000000ULL);
  const Mask s{kSign, kSign};
  return std::bit_cast<Pair>((std::bit_cast<Mask>(mag) & ~s) | (std::bit_cast<Mask>(sign) & s));
}
// True if the mask is true in both lanes.
[[gnu::always_inline]] inline bool all(Mask m) noexcept { return (m[0] & m[1]) != 0; }
// x truncated toward zero for |x| < 2^31 (the lanes' integer parts, exact there): the same values
// as static_cast<double>(static_cast<std::int64_t>(x)) lane by lane. Outside that range undefined.
[[gnu::always_inline]] inline Pair trunc_small(Pair x) noexcept {
#if defined(__SSE2__)
  return _mm_cvtepi32_pd(_mm_cvttpd_epi32(x));
#else
  return Pair{static_cast<double>(static_cast<std::int64_t>(x[0])),
              static_cast<double>(static_cast<std::int64_t>(x[1]))};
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
constexpr Pair operator/(double k, Pair a) noexcept { return {{k / a.v[0], k / a.v[1]}}; }
inline Pair sqrt(Pair x) noexcept { return {{std::sqrt(x.v[0]), std::sqrt(x.v[1])}}; }

struct Mask {
  bool v[2];
};
constexpr Mask less(Pair a, Pair b) noexcept { return {{a.v[0] < b.v[0], a.v[1] < b.v[1]}}; }
constexpr Mask less_equal(Pair a, Pair b) noexcept { return {{a.v[0] <= b.v[0], a.v[1] <= b.v[1]}}; }
constexpr Pair select(Mask m, Pair a, Pair b) noexcept {
  return {{m.v[0] ? a.v[0] : b.v[0], m.v[1] ? a.v[1] : b.v[1]}};
}
inline Mask signbit(Pair x) noexcept { return {{std::signbit(x.v[0]), std::signbit(x.v[1])}}; }
inline Pair abs(Pair x) noexcept { return {{std::abs(x.v[0]), std::abs(x.v[1])}}; }
inline Pair copysign(Pair mag, Pair sign) noexcept {
  return {{std::copysign(mag.v[0], sign.v[0]), std::copysign(mag.v[1], sign.v[1])}};
}
constexpr bool all(Mask m) noexcept { return m.v[0] && m.v[1]; }
constexpr Pair trunc_small(Pair x) noexcept {
  return {
      {static_cast<double>(static_cast<std::int64_t>(x.v[0])), static_cast<double>(static_cast<std::int64_t>(x.v[1]))}};
}

}  // namespace scalar_pair

#endif

// {a, b}.
[[gnu::always_inline]] constexpr Pair pair(double a, double b) noexcept { return Pair{a, b}; }
// {a, a}.
[[gnu::always_inline]] constexpr Pair broadcast(double a) noexcept { return Pair{a, a}; }

}  // namespace rotrax::simd
