#pragma once
/// Seeded, reproducible random numbers. The same seed gives the same sequence on every platform
/// (std::mt19937_64 is specified exactly; the distributions here are written out for that reason,
/// since std::normal_distribution differs between standard libraries).

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace onlinesurg {

/// A reproducible generator: uniform and Gaussian draws with a fixed algorithm.
class Random {
 public:
  explicit Random(std::uint64_t seed = 1) : engine_(seed) {}

  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (multiply-shift, no modulo bias worth noting for n << 2^64).
  std::uint64_t index(std::uint64_t n) {
    __extension__ using Wide = unsigned __int128;  // GCC/Clang extension, exact 64×64→128 product
    return static_cast<std::uint64_t>((static_cast<Wide>(engine_()) * n) >> 64);
  }
  /// Standard normal by Box-Muller (the second value is cached).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    const double radius = std::sqrt(-2.0 * std::log(u1));
    spare_ = radius * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return radius * std::cos(2.0 * std::numbers::pi * u2);
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  /// Raw 64 random bits.
  std::uint64_t bits() { return engine_(); }
  std::mt19937_64& engine() { return engine_; }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace onlinesurg
