#pragma once
/// \file
/// Exact sums: 128-bit fixed point with a unit of 2^-80 (in SI units: N, N m, J).
///
/// Floating-point addition is not associative, so a sum of contact forces depends on the order
/// of its terms, and the order depends on how the particles are numbered, chunked and split
/// between MPI ranks. Integer addition is associative. With `exact_sums` every contribution is
/// rounded once to the fixed-point grid (toward zero, 8.3e-25 in SI units) and added as an
/// integer, so the sum is the same bits in any order, on any number of threads or ranks; it is
/// rounded back to double once (within one ulp). This is the scheme of AMBER's GPU code (SPFP: 64-bit fixed-point
/// force sums; Le Grand, Goetz & Walker 2013, Comput. Phys. Commun. 184, 374), with 128 bits
/// so that one format covers a fine fragment's weight (1e-8 N at 1e-16 relative resolution) as
/// well as a hammer's impact (1e6 N).
///
/// Range: one contribution is at most 2^40 (1.1e12 N, N m or J); a larger one, or NaN, is
/// clamped there (a run that produces such a force has blown up already: the particle is sent
/// away and the non-finite or out-of-domain checks stop the run). A sum holds up to 2^47.
#include <cmath>
#include <cstdint>

#include "rubble/core/vec3.hpp"

namespace rubble {

__extension__ using Fixed = __int128; ///< a value times 2^80, truncated toward zero

inline constexpr double kFixedOne = 0x1p80;     ///< 1.0 in fixed point
inline constexpr double kFixedUnit = 0x1p-80;   ///< the fixed-point unit
inline constexpr double kFixedLimit = 0x1p120;  ///< 2^40 in fixed point: the largest term

/// x on the fixed-point grid, truncated toward zero, so that to_fixed(-x) = -to_fixed(x)
/// (the cross slot of a pair holds -f, its in-chunk twin subtracts f: both must give the same
/// integer). x 2^80 is split as h 2^62 + l with h = trunc(x 2^80 / 2^62): both parts are exact
/// doubles that fit 64-bit integers, and the conversions are one instruction each, so the
/// split is branch-free and vectorizes (the force loop splits a tile of contacts at once).
inline void split_fixed(double x, std::int64_t& h, std::int64_t& l) {
  double y = x * kFixedOne;
  y = std::fabs(y) < kFixedLimit ? y : std::copysign(kFixedLimit, y); // also NaN
  // the conversion truncates toward zero; h is the truncated double, so converting it back is
  // exact (std::trunc would do the same, but GCC 12 does not vectorize it)
  h = static_cast<std::int64_t>(y * 0x1p-62);
  l = static_cast<std::int64_t>(y - static_cast<double>(h) * 0x1p62); // exact: |l| < 2^62, a multiple of ulp(y)
}
/// h 2^62 + l
inline Fixed join_fixed(std::int64_t h, std::int64_t l) { return static_cast<Fixed>(h) * (Fixed{1} << 62) + l; }
/// x in fixed point as the two 64-bit halves of its two's complement (lo, hi): the split and
/// join above in 64-bit operations only, which vectorize (the force loop's tiles).
inline void fixed_limbs(double x, std::uint64_t& lo, std::uint64_t& hi) {
  std::int64_t h, l;
  split_fixed(x, h, l);
  const std::uint64_t a_lo = static_cast<std::uint64_t>(h) << 62;
  const std::uint64_t a_hi = static_cast<std::uint64_t>(h >> 2);  // arithmetic: h's sign
  const std::uint64_t b_hi = static_cast<std::uint64_t>(l >> 63); // 0 or all ones
  lo = a_lo + static_cast<std::uint64_t>(l);
  hi = a_hi + b_hi + (lo < a_lo ? 1u : 0u);
}
inline Fixed from_limbs(std::uint64_t lo, std::uint64_t hi) {
  __extension__ using U = unsigned __int128;
  return static_cast<Fixed>((static_cast<U>(hi) << 64) | lo);
}
inline Fixed to_fixed(double x) {
  std::int64_t h, l;
  split_fixed(x, h, l);
  return join_fixed(h, l);
}

/// v 2^-80 as a double: the high half (exact below 2^37 in SI units) plus the low half (rounded
/// to 53 bits), one more rounding in the sum, so within one ulp of the nearest double. Four
/// instructions without a branch; libgcc's correctly rounded conversion (__floattidf) made the
/// force gather five times slower. Either is a fixed function of v, which is what exactness
/// needs.
inline double to_double(Fixed v) {
  // on the magnitude: the halves of a negative value would cancel, and the low half's rounding
  // would then be large against the result
  __extension__ using U = unsigned __int128;
  const bool neg = v < 0;
  const U u = neg ? -static_cast<U>(v) : static_cast<U>(v);
  const double d = static_cast<double>(static_cast<std::uint64_t>(u >> 64)) * 0x1p-16 +
                   static_cast<double>(static_cast<std::uint64_t>(u)) * kFixedUnit;
  return neg ? -d : d;
}

/// A vector of exact sums.
struct FixedVec3 {
  Fixed x = 0, y = 0, z = 0;
  FixedVec3& operator+=(const FixedVec3& o) {
    x += o.x, y += o.y, z += o.z;
    return *this;
  }
  FixedVec3& operator-=(const FixedVec3& o) {
    x -= o.x, y -= o.y, z -= o.z;
    return *this;
  }
};
/// What a particle collects from its contacts in one force evaluation, in fixed point: two
/// cache lines, so that a partner's sums are two line fetches.
struct alignas(64) FixedSums {
  FixedVec3 f, t;
  Fixed strain = 0, roll = 0; ///< strain energy, implicit rolling magnitude
};
static_assert(sizeof(FixedSums) == 128);

inline FixedVec3 to_fixed(Vec3 a) { return {to_fixed(a.x), to_fixed(a.y), to_fixed(a.z)}; }
inline Vec3 to_double(const FixedVec3& a) { return {to_double(a.x), to_double(a.y), to_double(a.z)}; }

} // namespace rubble
