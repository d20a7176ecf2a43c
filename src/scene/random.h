// The scene generator's own PRNG (xoshiro256** seeded by SplitMix64): std:: distributions differ
// across standard libraries, and the same seed must give byte-identical scenes everywhere.
#pragma once
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>

namespace evorec::scene {

/// Deterministic generator; every draw is defined here, none delegates to <random>.
class Rng {
 public:
  explicit Rng(uint64_t seed) {
    for (auto& s : s_) s = SplitMix(seed);
  }
  /// 64 random bits.
  uint64_t Next() {
    const uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  /// Uniform in [0, 1) with 53 random bits.
  double Uniform() { return double(Next() >> 11) * 0x1.0p-53; }
  /// Uniform in [a, b).
  double Uniform(double a, double b) { return a + (b - a) * Uniform(); }
  /// Uniform integer in [0, n) (n > 0); the modulo bias is below 2^-40 for every n used here.
  uint64_t Index(uint64_t n) { return Next() % n; }
  /// Standard normal by Box-Muller (one value per call, the second is discarded for simplicity).
  double Gaussian() {
    const double u1 = 1.0 - Uniform();  // (0, 1]
    const double u2 = Uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  /// Uniformly distributed rotation (Shoemake's method on the unit quaternion sphere).
  Eigen::Matrix3d Rotation() {
    const double u1 = Uniform(), u2 = Uniform(), u3 = Uniform();
    const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
    const Eigen::Quaterniond q(b * std::cos(2 * M_PI * u3), a * std::sin(2 * M_PI * u2),
                               a * std::cos(2 * M_PI * u2), b * std::sin(2 * M_PI * u3));
    return q.normalized().toRotationMatrix();
  }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  uint64_t s_[4];
};

}  // namespace evorec::scene
