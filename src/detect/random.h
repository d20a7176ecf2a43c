// A tiny portable RNG (SplitMix64) for the detector's own seeded choices: std distributions
// differ between standard libraries, this does not.
#pragma once
#include <cstdint>

namespace evorec::detect {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform integer in [0, n) (n > 0).
  uint64_t Below(uint64_t n) { return Next() % n; }
  /// Uniform double in [0, 1).
  double Uniform() { return double(Next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  uint64_t state_;
};

}  // namespace evorec::detect
