// The project's own random numbers (docs/model.md section 8): xoshiro256**
// seeded by SplitMix64, with uniform and normal transforms of our own, so that
// every standard library gives the same platoons.
#ifndef SIMCORE_SRC_RNG_H_
#define SIMCORE_SRC_RNG_H_

#include <cmath>
#include <cstdint>

namespace simcore {

inline uint64_t SplitMix64(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  explicit Rng(uint64_t seed) {
    uint64_t sm = seed;
    for (uint64_t& w : s_) w = SplitMix64(&sm);
  }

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

  // [0, 1), 53 random bits.
  double Uniform01() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  // Integer in [0, bound), bound >= 1 (bound is tiny here: multiply-shift bias
  // is below 2^-58).
  uint32_t Below(uint32_t bound) {
    return static_cast<uint32_t>(
        (static_cast<unsigned __int128>(Next()) * bound) >> 64);
  }
  // Standard normal by Marsaglia's polar method (one variate per call; the
  // second of each pair is discarded so that every draw costs the same).
  double StandardNormal() {
    for (;;) {
      const double u = 2.0 * Uniform01() - 1.0;
      const double v = 2.0 * Uniform01() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }
  double Normal(double mean, double sd) { return mean + sd * StandardNormal(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace simcore

#endif  // SIMCORE_SRC_RNG_H_
