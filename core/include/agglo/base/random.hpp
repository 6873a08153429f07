#pragma once
// Random numbers that are the same on every platform and library version: the 64-bit Mersenne
// Twister (fully specified by the standard) with our own conversion to [0, 1), since
// std::uniform_real_distribution is implementation-defined.
#include <cstdint>
#include <random>

namespace agglo {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace agglo
