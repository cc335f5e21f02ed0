// The project's own random numbers (docs/model.md section 8): xoshiro256**
// seeded by SplitMix64, with uniform and normal transforms of our own, so that
// every standard library gives the same platoons.
#ifndef SIMCORE_SRC_RNG_H_
#define SIMCORE_SRC_RNG_H_

#include <cassert>
#include <cmath>
#include <cstdint>
#include <optional>

#include "det_math.h"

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
  // second of each pair is discarded so that every draw costs the same). The
  // log is our own (det_math.h): the same bits whatever libm the CPU selects.
  double StandardNormal() {
    for (;;) {
      const double u = 2.0 * Uniform01() - 1.0;
      const double v = 2.0 * Uniform01() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * DetLog(s) / s);
    }
  }
  double Normal(double mean, double sd) { return mean + sd * StandardNormal(); }

 private:
  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// What a draw is for (docs/model.md section 8). The purposes of the paper's
// platoon share the iteration's base stream, drawn in the order of their keys
// (vehicles, geometry, drivers, ICV placement: the order the platoon has always
// been drawn in, so today's platoons keep their values). Every later purpose
// has a stream of its own, seeded from the iteration's stream seed and its key,
// so that a new kind of draw never shifts an existing one. Keys are stable:
// append, never renumber.
enum class StreamPurpose : uint8_t {
  // The base stream, in this order.
  kVehicles = 0,      // masses, maximum decelerations
  kGeometry = 1,      // initial speed, headways
  kDrivers = 2,       // HV reaction times, sensitivities
  kIcvPlacement = 3,  // the order in which followers become ICVs
  // Streams of their own (keys from kFirstOwnStream on).
  kFleetClasses = 16,  // vehicle classes of a mixed fleet
  kV2vLoss = 17,       // V2V message latencies and losses
  kDriverModel = 18,   // per-driver parameters of hv.model (gipps)
  // Scenarios (docs/model.md section 11).
  kIcvCluster = 24,    // where icv.placement = clustered puts its block
  kInitialSpeed = 25,  // platoon.v0_distribution = normal
};
inline constexpr uint8_t kFirstOwnStream = 16;
inline constexpr uint8_t kOwnStreams = 16;  // keys 16..31

// The random streams of one iteration, by purpose.
class IterationStreams {
 public:
  explicit IterationStreams(uint64_t stream_seed)
      : seed_(stream_seed), base_(stream_seed) {}

  Rng& For(StreamPurpose purpose) {
    const uint8_t key = static_cast<uint8_t>(purpose);
    if (key < kFirstOwnStream) {
      // The base stream's purposes are drawn in the order of their keys.
      assert(key >= last_base_key_);
      last_base_key_ = key;
      return base_;
    }
    const uint8_t slot = key - kFirstOwnStream;
    assert(slot < kOwnStreams);
    if (!own_[slot]) own_[slot].emplace(OwnSeed(seed_, key));
    return *own_[slot];
  }

  // The seed of purpose `key`'s own stream: a SplitMix64 of the stream seed
  // and the key (distinct from the base stream's, which is the seed itself).
  static uint64_t OwnSeed(uint64_t stream_seed, uint8_t key) {
    uint64_t state = stream_seed ^ (0x6a09e667f3bcc909ULL * (key + 1ULL));
    return SplitMix64(&state);
  }

 private:
  uint64_t seed_;
  Rng base_;
  uint8_t last_base_key_ = 0;
  std::optional<Rng> own_[kOwnStreams];
};

}  // namespace simcore

#endif  // SIMCORE_SRC_RNG_H_
