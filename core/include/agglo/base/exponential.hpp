#pragma once
// e^x with the same bits on every processor for 2^-54 <= |x| < 512 (and 1 + x below), in a form
// the vector kernels can call: the liquid bridge's decay (laws/bridge_richefeu.hpp) is an
// exponential per stretched bridge and step, and std::exp neither vectorises nor gives the same
// bits on every C library. Beyond 512 it is the C library's std::exp (e^-512 ~ 1e-222: no force
// a bridge's sum can tell apart from 0).
//
// The method is Tang's table-driven one, as the GNU C library computes exp() since version 2.28
// (on processors with FMA): x = k ln2 / 128 + r with k = round(128 x / ln 2) and |r| <= ln2 / 256,
// e^x = 2^(k/128) e^r, 2^(k/128) = 2^(k div 128) H (1 + t) from a 128-entry table
// (base/exponential_table.hpp, made by scripts/exponential-table), e^r - 1 by a degree-5
// polynomial. The operations, their order and their fused multiply-adds are those of that library's
// FMA build, so that on it (Debian 12, glibc 2.36, and any since 2.28) agglo::exponential(x) is
// std::exp(x) to the bit, which tests/test_exponential.cpp checks over millions of arguments: the
// results published before this function existed rerun to the same bits. Its error is that
// library's, below 0.52 ulp.
//
// std::fma is exact by definition, so the bits do not depend on the processor: an FMA
// instruction inline in GCC's AVX-512 and AVX2 clones (base/vector_clones.hpp), a call to the C
// library's fma elsewhere (its baseline clone, clang's builds: slower, the same bits).
#include <bit>
#include <cmath>
#include <cstdint>

#include "agglo/base/exponential_table.hpp"

namespace agglo {

namespace exponential_detail {
inline constexpr double kInvLn2N = 0x1.71547652b82fep+7;  // 128 / ln 2
// -ln 2 / 128 in two parts: the high one with 17 trailing zero bits, so that k * high is exact.
inline constexpr double kNegLn2HighN = -0x1.62e42fefa0000p-8;
inline constexpr double kNegLn2LowN = -0x1.cf79abc9e3b3ap-47;
// Adding it rounds 128 x / ln 2 to an integer k held in the low bits of the sum's significand.
inline constexpr double kShift = 0x1.8p52;
// e^r ~ 1 + r + C2 r^2 + C3 r^3 + C4 r^4 + C5 r^5 on |r| <= ln2 / 256 (a minimax fit).
inline constexpr double kC2 = 0x1.ffffffffffdbdp-2;
inline constexpr double kC3 = 0x1.555555555543cp-3;
inline constexpr double kC4 = 0x1.55555cf172b91p-5;
inline constexpr double kC5 = 0x1.1111167a4d017p-7;

// Whether x lies where the table path holds: 2^-54 <= |x| < 512 (below, e^x rounds to 1 + x;
// above, the result leaves the normal range or overflows).
inline bool in_main_range(double x) {
  const std::uint64_t top = (std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff;
  return top - 0x3c9 < 0x3f;  // 0x3c9: the exponent of 2^-54; 0x3c9 + 0x3f: that of 512
}

// The table path, valid where in_main_range(x): no branch, so that a loop over it vectorises.
inline double main_path(double x) {
  const double shifted = std::fma(x, kInvLn2N, kShift);
  const std::uint64_t ki = std::bit_cast<std::uint64_t>(shifted);
  const double kd = shifted - kShift;
  const double r = std::fma(kd, kNegLn2LowN, std::fma(kd, kNegLn2HighN, x));
  const std::uint64_t index = 2 * (ki % 128);
  const double tail = std::bit_cast<double>(kExponentialTable[index]);
  const double scale = std::bit_cast<double>(kExponentialTable[index + 1] + (ki << 45));
  const double r2 = r * r;
  const double low = std::fma(std::fma(r, kC3, kC2), r2, r + tail);
  const double tmp = std::fma(r2 * r2, std::fma(r, kC5, kC4), low);
  return std::fma(scale, tmp, scale);
}
}  // namespace exponential_detail

// e^x. Outside 2^-54 <= |x| < 512 it is 1 + x for the tiny (a bridge at a gap of a few ulps or
// none), and the C library's std::exp for the large, the infinite and NaN.
inline double exponential(double x) {
  if (exponential_detail::in_main_range(x)) return exponential_detail::main_path(x);
  if (std::abs(x) < 0x1p-54) return 1.0 + x;
  return std::exp(x);
}

}  // namespace agglo
