// The limit probe of the batched engine (README, "Benchmarks"): the
// arithmetic of one SD step (gap, SD's command, the clamp, eq. (13), the min
// gap and TTC) for N lanes of an 11-car platoon, a structure of arrays
// [car][lane], with exact IEEE arithmetic (ternary min/max, -ffp-contract=off,
// no fast-math): what a step costs when it is nothing but its arithmetic.
// Built once per instruction-set path (bench/CMakeLists.txt: step_probe_sse2,
// _avx2, _avx512); prints ns per vehicle-step of one thread's CPU time.
//   build/step_probe_avx512 [LANES=16] [STEPS=2000000]
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

constexpr int kCars = 11;

// This thread's CPU time [s]: a busy machine's waits are not counted.
double ThreadSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) +
         1e-9 * static_cast<double>(ts.tv_nsec);
}

template <int L>
double Probe(long steps) {
  std::vector<double> x(kCars * L), v(kCars * L), a(kCars * L), ad(kCars * L),
      len(kCars * L), d(kCars * L), gmin(L), tmin(L);
  for (int i = 0; i < kCars; ++i) {
    for (int l = 0; l < L; ++l) {
      x[i * L + l] = -i * (50.0 + l);
      v[i * L + l] = 30.0 - 0.01 * l;
      len[i * L + l] = 4.5;
      d[i * L + l] = 5.5;
    }
  }
  for (int l = 0; l < L; ++l) gmin[l] = tmin[l] = 1e300;
  double* __restrict X = x.data();
  double* __restrict V = v.data();
  double* __restrict A = a.data();
  double* __restrict AD = ad.data();
  const double* __restrict LEN = len.data();
  const double* __restrict D = d.data();
  const double dt = 0.1, tau = 0.5, th = 1.0, eps = 1.0, amax = 2.0;
  const double c_old = (tau - dt) / tau, c_des = dt / tau;
  const double t0 = ThreadSeconds();
  for (long k = 0; k < steps; ++k) {
    for (int l = 0; l < L; ++l) AD[l] = V[l] > 0.0 ? -D[l] * 0.01 : 0.0;
    for (int i = 1; i < kCars; ++i) {
      for (int l = 0; l < L; ++l) {
        const int j = i * L + l, p = j - L;
        const double gap = X[p] - X[j] - LEN[p];
        const double vv = V[j], vp = V[p];
        const double s_safe = th * vv + eps;
        const double r = (vp * vp - vv * vv) / (2.0 * (gap - s_safe));
        double c = vp >= vv ? 0.0 : (gap <= s_safe ? -D[j] : r);
        c = c < -D[j] ? -D[j] : (amax < c ? amax : c);
        AD[j] = c;
      }
    }
    for (int j = 0; j < kCars * L; ++j) {
      const double vo = V[j], ao = A[j];
      X[j] += vo * dt;
      double vn = vo + ao * dt;
      vn = vn < 0.0 ? 0.0 : vn;
      double an = c_old * ao + c_des * AD[j];
      an = (vn == 0.0 && an < 0.0) ? 0.0 : an;
      V[j] = vn;
      A[j] = an;
    }
    for (int i = 1; i < kCars; ++i) {
      for (int l = 0; l < L; ++l) {
        const int j = i * L + l, p = j - L;
        const double gap = X[p] - X[j] - LEN[p];
        gmin[l] = gap < gmin[l] ? gap : gmin[l];
        const double closing = V[j] - V[p];
        const double g = gap < 0.0 ? 0.0 : gap;
        const double t = g / closing;
        tmin[l] = (closing > 0.0 && g < tmin[l] * closing)
                      ? (t < tmin[l] ? t : tmin[l])
                      : tmin[l];
      }
    }
    // Keep the platoon moving (the probe measures arithmetic, not a stop).
    if ((k & 255) == 255) {
      for (int j = 0; j < kCars * L; ++j) V[j] = 30.0, A[j] = 0.0;
    }
  }
  const double s = ThreadSeconds() - t0;
  double sink = 0.0;
  for (int l = 0; l < L; ++l) sink += gmin[l] + tmin[l];
  if (sink == 12345.0) std::puts("");
  return s * 1e9 / (static_cast<double>(steps) * L * kCars);
}

}  // namespace

int main(int argc, char** argv) {
  const int lanes = argc > 1 ? std::atoi(argv[1]) : 16;
  const long steps = argc > 2 ? std::atol(argv[2]) : 2000000;
  double ns = 0.0;
  switch (lanes) {
    case 4:
      ns = Probe<4>(steps);
      break;
    case 8:
      ns = Probe<8>(steps);
      break;
    case 16:
      ns = Probe<16>(steps);
      break;
    case 32:
      ns = Probe<32>(steps);
      break;
    default:
      std::fprintf(stderr, "step_probe: LANES must be 4, 8, 16 or 32\n");
      return 2;
  }
  std::printf("%.3f ns per vehicle-step (%d lanes, %ld steps)\n", ns, lanes,
              steps);
  return 0;
}
