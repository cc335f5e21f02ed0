// No allocation inside the per-step loop: an iteration allocates the same
// whether it runs 50 or 600 steps.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "simcore/simulation.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
// The replaced operator new takes its memory from malloc, so free is its match
// (GCC's -Wmismatched-new-delete sees the built-in new at -O1).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace simcore {
namespace {

long AllocationsOfOneIteration(Simulator& sim, Algorithm alg,
                               IterationRecord* rec, int* steps) {
  const long before = g_allocations.load();
  sim.Run(alg, 0.5, 42, 11, rec);
  *steps = rec->steps;
  return g_allocations.load() - before;
}

TEST(AllocationTest, StepsDoNotAllocate) {
  for (Algorithm alg : {Algorithm::kDB, Algorithm::kSD, Algorithm::kSMC}) {
    Params short_run, long_run;
    short_run.time.t_max_s = 3.0;
    long_run.time.t_max_s = 60.0;
    long_run.time.v_stop_mps = 1e-9;  // run to t_max
    short_run.time.v_stop_mps = 1e-9;
    Simulator a(short_run), b(long_run);
    IterationRecord ra, rb;
    int sa = 0, sb = 0;
    // Warm up: first use creates the controller and sizes the buffers.
    AllocationsOfOneIteration(a, alg, &ra, &sa);
    AllocationsOfOneIteration(b, alg, &rb, &sb);
    const long na = AllocationsOfOneIteration(a, alg, &ra, &sa);
    const long nb = AllocationsOfOneIteration(b, alg, &rb, &sb);
    EXPECT_EQ(sa, 30);
    EXPECT_GT(sb, 2 * sa) << AlgorithmName(alg);
    EXPECT_EQ(na, nb) << AlgorithmName(alg)
                      << ": allocations grow with the steps";
  }
}

}  // namespace
}  // namespace simcore
