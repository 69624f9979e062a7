// Two doubles computed side by side, for kernels with two independent evaluations of the same
// formula (two slerps of one De Casteljau level, the sine and cosine polynomials of one argument).
// With GCC and Clang, Pair is their vector extension: one SSE2 register on x86-64 (SSE2 is part of
// the x86-64 baseline, so no -march is needed) and plain scalar code on a target without such
// registers. Any other compiler, or ROTRAX_SCALAR_PAIR, selects a struct of two doubles with the
// same operations (the portable fallback; tests/plan/CMakeLists.txt builds the De Casteljau test
// with it too). Every operation is lane by lane, IEEE double, in the order written, in both.
// Mask is a lane-by-lane truth value (less, less_equal, signbit; & of two) for select (m ? a : b without a
// branch, for kernels whose branch per call is unpredictable), and_mask, negate_where, count_true
// and all.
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

[[gnu::always_inline]] inline Pair sqrt(Pair x) noexcept {
#if defined(__SSE2__)
  return _mm_sqrt_pd(x);
#else
  return Pair{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

#if defined(__SSE2__)
// A lane-by-lane truth value: all bits set (true) or clear (false) per lane, in an SSE2 register.
// Operated on by intrinsics: GCC 12 turns a vector-extension comparison result that is combined or
// reinterpreted into per-lane scalar code (lane extraction, and 1, negation), several times the
// one instruction these take.
struct Mask {
  __m128d bits;
};
[[gnu::always_inline]] inline Mask operator&(Mask a, Mask b) noexcept { return {_mm_and_pd(a.bits, b.bits)}; }
[[gnu::always_inline]] inline Mask less(Pair a, Pair b) noexcept { return {_mm_cmplt_pd(a, b)}; }
[[gnu::always_inline]] inline Mask less_equal(Pair a, Pair b) noexcept { return {_mm_cmple_pd(a, b)}; }
// m ? a : b per lane (by bits: no branch).
[[gnu::always_inline]] inline Pair select(Mask m, Pair a, Pair b) noexcept {
  return _mm_or_pd(_mm_and_pd(m.bits, a), _mm_andnot_pd(m.bits, b));
}
// The sign bit per lane (true for -0.0 and negative NaN too, as std::signbit): the high 32-bit
// halves' sign, by an arithmetic shift.
[[gnu::always_inline]] inline Mask signbit(Pair x) noexcept {
  return {_mm_castsi128_pd(_mm_srai_epi32(_mm_shuffle_epi32(_mm_castpd_si128(x), 0xF5), 31))};
}
// |x| and std::copysign(mag, sign) per lane (by the sign bit, as std::abs and std::copysign).
[[gnu::always_inline]] inline Pair abs(Pair x) noexcept { return _mm_andnot_pd(_mm_set1_pd(-0.0), x); }
[[gnu::always_inline]] inline Pair copysign(Pair mag, Pair sign) noexcept {
  const __m128d s = _mm_set1_pd(-0.0);
  return _mm_or_pd(_mm_andnot_pd(s, mag), _mm_and_pd(s, sign));
}
// True if the mask is true in both lanes (movmskpd: no lane extraction).
[[gnu::always_inline]] inline bool all(Mask m) noexcept { return _mm_movemask_pd(m.bits) == 3; }
// m ? a : +0 per lane (one bitwise and).
[[gnu::always_inline]] inline Pair and_mask(Mask m, Pair a) noexcept { return _mm_and_pd(m.bits, a); }
// m ? -a : a per lane (the sign bit flipped: one and, one xor).
[[gnu::always_inline]] inline Pair negate_where(Mask m, Pair a) noexcept {
  return _mm_xor_pd(a, _mm_and_pd(m.bits, _mm_set1_pd(-0.0)));
}
// How many of the three masks are true, per lane (each true lane is -1: an integer sum; its low
// 32 bits hold it).
[[gnu::always_inline]] inline void count_true(Mask a, Mask b, Mask c, int& lane0, int& lane1) noexcept {
  const __m128i s =
      _mm_add_epi64(_mm_add_epi64(_mm_castpd_si128(a.bits), _mm_castpd_si128(b.bits)), _mm_castpd_si128(c.bits));
  lane0 = -_mm_cvtsi128_si32(s);
  lane1 = -_mm_cvtsi128_si32(_mm_unpackhi_epi64(s, s));
}
// a < b ? a : b and a > b ? a : b per lane (minpd and maxpd: b if either is NaN).
[[gnu::always_inline]] inline Pair min(Pair a, Pair b) noexcept { return _mm_min_pd(a, b); }
[[gnu::always_inline]] inline Pair max(Pair a, Pair b) noexcept { return _mm_max_pd(a, b); }
// x truncated toward zero for |x| < 2^31 (the lanes' integer parts, exact there): the same values
// as static_cast<double>(static_cast<std::int64_t>(x)) lane by lane. Outside that range undefined.
[[gnu::always_inline]] inline Pair trunc_small(Pair x) noexcept { return _mm_cvtepi32_pd(_mm_cvttpd_epi32(x)); }
#else
// A lane-by-lane truth value: all bits set (true) or clear (false) per lane, as the compiler's
// vector comparisons give it.
using Mask = decltype(Pair{} < Pair{});
[[gnu::always_inline]] inline Mask less(Pair a, Pair b) noexcept { return a < b; }
[[gnu::always_inline]] inline Mask less_equal(Pair a, Pair b) noexcept { return a <= b; }
[[gnu::always_inline]] inline Pair select(Mask m, Pair a, Pair b) noexcept {
  return std::bit_cast<Pair>((m & std::bit_cast<Mask>(a)) | (~m & std::bit_cast<Mask>(b)));
}
[[gnu::always_inline]] inline Mask signbit(Pair x) noexcept { return std::bit_cast<Mask>(x) < Mask{0, 0}; }
[[gnu::always_inline]] inline Pair abs(Pair x) noexcept {
  constexpr auto kMagnitude = static_cast<std::int64_t>(0x7fffffffffffffffULL);
  return std::bit_cast<Pair>(std::bit_cast<Mask>(x) & Mask{kMagnitude, kMagnitude});
}
[[gnu::always_inline]] inline Pair copysign(Pair mag, Pair sign) noexcept {
  constexpr auto kSign = static_cast<std::int64_t>(0x8000000000000000ULL);
  const Mask s{kSign, kSign};
  return std::bit_cast<Pair>((std::bit_cast<Mask>(mag) & ~s) | (std::bit_cast<Mask>(sign) & s));
}
[[gnu::always_inline]] inline bool all(Mask m) noexcept { return (m[0] & m[1]) != 0; }
[[gnu::always_inline]] inline Pair and_mask(Mask m, Pair a) noexcept {
  return std::bit_cast<Pair>(m & std::bit_cast<Mask>(a));
}
[[gnu::always_inline]] inline Pair negate_where(Mask m, Pair a) noexcept {
  constexpr auto kSign = static_cast<std::int64_t>(0x8000000000000000ULL);
  return std::bit_cast<Pair>(std::bit_cast<Mask>(a) ^ (m & Mask{kSign, kSign}));
}
[[gnu::always_inline]] inline void count_true(Mask a, Mask b, Mask c, int& lane0, int& lane1) noexcept {
  const Mask s = a + b + c;
  lane0 = static_cast<int>(-s[0]);
  lane1 = static_cast<int>(-s[1]);
}
[[gnu::always_inline]] inline Pair min(Pair a, Pair b) noexcept {
  return Pair{a[0] < b[0] ? a[0] : b[0], a[1] < b[1] ? a[1] : b[1]};
}
[[gnu::always_inline]] inline Pair max(Pair a, Pair b) noexcept {
  return Pair{a[0] > b[0] ? a[0] : b[0], a[1] > b[1] ? a[1] : b[1]};
}
[[gnu::always_inline]] inline Pair trunc_small(Pair x) noexcept {
  return Pair{static_cast<double>(static_cast<std::int64_t>(x[0])),
              static_cast<double>(static_cast<std::int64_t>(x[1]))};
}
#endif

// p itself, but opaque to the optimizer: GCC 12 (generic tuning) builds a constant pair whose two
// lanes are equal by a scalar load and a shuffle, two instructions at every use, instead of using
// it from memory; read through this pointer it is loaded as it is or folded into the arithmetic
// (one address computation per call). For constant tables of pairs (kernel coefficients).
template <class T>
[[gnu::always_inline]] inline const T* opaque(const T* p) noexcept {
  asm("" : "+r"(p));
  return p;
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
constexpr Mask operator&(Mask a, Mask b) noexcept { return {{a.v[0] && b.v[0], a.v[1] && b.v[1]}}; }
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
constexpr Pair min(Pair a, Pair b) noexcept {
  return {{a.v[0] < b.v[0] ? a.v[0] : b.v[0], a.v[1] < b.v[1] ? a.v[1] : b.v[1]}};
}
constexpr Pair max(Pair a, Pair b) noexcept {
  return {{a.v[0] > b.v[0] ? a.v[0] : b.v[0], a.v[1] > b.v[1] ? a.v[1] : b.v[1]}};
}
constexpr Pair and_mask(Mask m, Pair a) noexcept { return {{m.v[0] ? a.v[0] : 0.0, m.v[1] ? a.v[1] : 0.0}}; }
constexpr Pair negate_where(Mask m, Pair a) noexcept {
  return {{m.v[0] ? -a.v[0] : a.v[0], m.v[1] ? -a.v[1] : a.v[1]}};
}
constexpr void count_true(Mask a, Mask b, Mask c, int& lane0, int& lane1) noexcept {
  lane0 = static_cast<int>(a.v[0]) + static_cast<int>(b.v[0]) + static_cast<int>(c.v[0]);
  lane1 = static_cast<int>(a.v[1]) + static_cast<int>(b.v[1]) + static_cast<int>(c.v[1]);
}
constexpr Pair trunc_small(Pair x) noexcept {
  return {
      {static_cast<double>(static_cast<std::int64_t>(x.v[0])), static_cast<double>(static_cast<std::int64_t>(x.v[1]))}};
}

template <class T>
constexpr const T* opaque(const T* p) noexcept {
  return p;
}

}  // namespace scalar_pair

#endif

// {a, b}.
[[gnu::always_inline]] constexpr Pair pair(double a, double b) noexcept { return Pair{a, b}; }
// {a, a}.
[[gnu::always_inline]] constexpr Pair broadcast(double a) noexcept { return Pair{a, a}; }

}  // namespace rotrax::simd
