// Seeded random streams. One master seed is split into named, independent streams (one per robot,
// sensor and link), so adding a stream never changes the numbers another stream draws.
#pragma once
#include <cstdint>
#include <string_view>

namespace formsim {

class RngStream {
 public:
  // Stream `name` derived from `master_seed`; the same pair always gives the same sequence.
  RngStream(std::uint64_t master_seed, std::string_view name);
  std::uint64_t NextU64();
  double Uniform01();                          // in [0, 1)
  double Gaussian(double mean, double stddev);  // Box-Muller, portable across standard libraries
  bool Bernoulli(double p);                     // true with probability p

 private:
  std::uint64_t s_[4];  // xoshiro256** state
  bool has_spare_ = false;
  double spare_ = 0.0;
};

// SplitMix64 step: a well-mixed 64-bit value from `x` (used for seeding).
std::uint64_t SplitMix64(std::uint64_t& x);

}  // namespace formsim
