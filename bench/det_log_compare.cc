// build/det_log_compare N SEED [list]: draws N arguments of the polar method's
// log as the random stream does (s = u^2 + v^2 in (0, 1) from xoshiro256**),
// and prints how many of libm's log() differ from simcore's DetLog, how many
// DetLog calls took the accurate path, and a digest of libm's results (run it
// under GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA,-AVX512F and without: the
// digests differ where libm's variants do, DetLog's never).
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "det_math.h"
#include "rng.h"

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 20000000;
  const uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 42;
  // With a third argument "list": one line per difference (index, s, DetLog,
  // libm, in hex) on stderr.
  const bool list = argc > 3 && std::strcmp(argv[3], "list") == 0;
  simcore::Rng rng(seed);
  long drawn = 0, differ = 0, differ_by_more = 0;
  uint64_t libm_digest = 0, ours_digest = 0;
  auto mix = [](uint64_t h, double v) {
    uint64_t b;
    std::memcpy(&b, &v, sizeof b);
    return (h ^ b) * 0x100000001b3ULL;
  };
  while (drawn < n) {
    const double u = 2.0 * rng.Uniform01() - 1.0;
    const double v = 2.0 * rng.Uniform01() - 1.0;
    const double s = u * u + v * v;
    if (!(s > 0.0 && s < 1.0)) continue;
    ++drawn;
    const double libm = std::log(s);
    const double ours = simcore::DetLog(s);
    libm_digest = mix(libm_digest, libm);
    ours_digest = mix(ours_digest, ours);
    if (libm != ours) {
      ++differ;
      if (list)
        std::fprintf(stderr, "%ld %a %a %a\n", drawn - 1, s, ours, libm);
      if (std::nextafter(libm, ours) != ours) ++differ_by_more;
    }
  }
  std::printf(
      "inputs %ld  libm!=DetLog %ld (by more than 1 ulp: %ld)  accurate path "
      "%llu  libm digest %016llx  DetLog digest %016llx\n",
      drawn, differ, differ_by_more,
      static_cast<unsigned long long>(simcore::DetLogSlowPathCount()),
      static_cast<unsigned long long>(libm_digest),
      static_cast<unsigned long long>(ours_digest));
  return 0;
}
