// agglo::exponential() (base/exponential.hpp) against numbers worked out independently: its table
// against 2^(k/128) in long double, its values against expl() in long double (the error bound of
// the method, 0.52 ulp), and against the C library's exp() to the bit where that library is the
// GNU one with FMA (the results computed with std::exp before rerun to the same bits).
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "agglo/base/exponential.hpp"

namespace agglo {
namespace {

// The arguments the liquid bridges meet (x = -h / lambda in [-h_max / lambda, 0]), the whole range
// of the table path on both sides, tiny ones, the edges of the range, and the special values.
std::vector<double> arguments(std::size_t random_count) {
  std::vector<double> x = {0.0,
                           -0.0,
                           0x1p-54,
                           -0x1p-54,
                           std::nextafter(0x1p-54, 0.0),
                           0x1p-60,
                           -0x1p-1074,
                           512.0,
                           -512.0,
                           std::nextafter(512.0, 0.0),
                           std::nextafter(-512.0, 0.0),
                           -708.3964185322641,  // e^x near the smallest normal
                           -745.1332191019411,  // near the smallest subnormal
                           -746.0,
                           709.782712893384,  // near the largest double
                           710.0,
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN(),
                           1.0,
                           -1.0,
                           std::log(2.0),
                           -std::log(2.0) / 256.0};
  std::mt19937_64 random(20261224);
  std::uniform_real_distribution<double> bridges(-40.0, 0.0), whole(-745.0, 709.0),
      exponent(-60.0, 9.0);
  for (std::size_t k = 0; k < random_count; ++k) {
    x.push_back(bridges(random));
    x.push_back(whole(random));
    // Log-uniform magnitudes, both signs: every binade of the table path and below it.
    const double magnitude = std::exp2(exponent(random));
    x.push_back(k % 2 == 0 ? magnitude : -magnitude);
  }
  return x;
}

TEST(Exponential, TableHoldsTwoToTheKOver128) {
  if (std::numeric_limits<long double>::digits < 64)
    GTEST_SKIP() << "long double is no wider than double here";
  for (int k = 0; k < 128; ++k) {
    const double tail = std::bit_cast<double>(kExponentialTable[2 * k]);
    const double high =
        std::bit_cast<double>(kExponentialTable[2 * k + 1] + (static_cast<std::uint64_t>(k) << 45));
    const long double exact = std::exp2l(static_cast<long double>(k) / 128.0L);
    SCOPED_TRACE(::testing::Message() << "k = " << k);
    // H_k is 2^(k/128) rounded to a double, t_k the rest relative to it: far below a double's
    // precision, checked to long double's (about 1e-19).
    EXPECT_LE(std::abs(static_cast<long double>(high) - exact), 0x1p-53L * exact);
    EXPECT_LT(std::abs(tail), 0x1p-53);
    const long double rebuilt =
        static_cast<long double>(high) + static_cast<long double>(high) * tail;
    EXPECT_LE(std::abs(rebuilt - exact), 4e-19L * exact);
  }
}

TEST(Exponential, IsWithinTheMethodsErrorOfTheExactValue) {
  if (std::numeric_limits<long double>::digits < 64)
    GTEST_SKIP() << "long double is no wider than double here: no exact value to compare with";
  std::size_t checked = 0;
  double worst = 0.0;
  for (const double x : arguments(400000)) {
    if (!(std::abs(x) < 708.0)) continue;  // normal results only: ulps defined as for doubles
    const long double exact = std::exp(static_cast<long double>(x));
    const double got = exponential(x);
    const long double ulp = std::ldexp(1.0L, std::ilogb(static_cast<double>(exact)) - 52);
    const double error = static_cast<double>(std::abs(static_cast<long double>(got) - exact) / ulp);
    worst = std::max(worst, error);
    ++checked;
    if (error > 0.52) ADD_FAILURE() << "exponential(" << x << ") off by " << error << " ulp";
  }
  EXPECT_GT(checked, 1000000u);
  std::cout << checked << " arguments, worst error " << worst << " ulp\n";
  EXPECT_LT(worst, 0.52);
}

TEST(Exponential, SpecialValues) {
  EXPECT_EQ(exponential(0.0), 1.0);
  EXPECT_EQ(exponential(-0.0), 1.0);
  EXPECT_EQ(exponential(-1e-300), 1.0);
  EXPECT_EQ(exponential(-800.0), 0.0);
  EXPECT_EQ(exponential(-std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(exponential(800.0), std::numeric_limits<double>::infinity());
  EXPECT_TRUE(std::isnan(exponential(std::numeric_limits<double>::quiet_NaN())));
  // e^x subnormal, not flushed to 0.
  EXPECT_GT(exponential(-720.0), 0.0);
  EXPECT_LT(exponential(-720.0), std::numeric_limits<double>::min());
}

// The C library whose exp() this function reproduces: the GNU one since 2.28, on a processor with
// FMA (its exp() is another build elsewhere). Anywhere else there is nothing to compare the bits
// to; the tests above still bound the error.
bool c_library_exp_is_the_method() {
#if defined(__GLIBC__) && (__GLIBC__ > 2 || (__GLIBC__ == 2 && __GLIBC_MINOR__ >= 28)) && \
    defined(__x86_64__)
  return __builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2");  // glibc's FMA build
#else
  return false;
#endif
}

TEST(Exponential, IsTheCLibrarysExpToTheBit) {
  if (!c_library_exp_is_the_method())
    GTEST_SKIP() << "the C library's exp() is not the GNU one on a processor with FMA";
  std::size_t differ = 0;
  const std::vector<double> x = arguments(2000000);
  for (const double a : x) {
    const double got = exponential(a), expected = std::exp(a);
    if (std::bit_cast<std::uint64_t>(got) != std::bit_cast<std::uint64_t>(expected) &&
        !(std::isnan(got) && std::isnan(expected))) {
      if (++differ <= 5)
        ADD_FAILURE() << "exponential(" << a << ") = " << got << ", exp " << expected;
    }
  }
  EXPECT_EQ(differ, 0u) << "of " << x.size();
  EXPECT_GT(x.size(), 6000000u);
}

}  // namespace
}  // namespace agglo
