// The cooperative stop of a run (Simulator::set_cancel_flag): a flag that is
// never set changes nothing, bit for bit; a set flag stops the run before its
// next step and says so.
#include <gtest/gtest.h>

#include <atomic>
#include <cstring>

#include "simcore/simulation.h"

namespace simcore {
namespace {

bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(CancelFlagTest, AFlagNeverSetGivesBitIdenticalRecords) {
  Params params;
  Simulator plain(params), watched(params);
  std::atomic<bool> stop{false};
  watched.set_cancel_flag(&stop);
  for (Algorithm a : {Algorithm::kSD, Algorithm::kTKED}) {
    for (uint64_t it = 0; it < 4; ++it) {
      IterationRecord x, y;
      plain.Run(a, 0.5, 7, it, &x);
      watched.Run(a, 0.5, 7, it, &y);
      EXPECT_FALSE(watched.cancelled());
      EXPECT_EQ(x.steps, y.steps);
      EXPECT_EQ(x.crashes, y.crashes);
      EXPECT_EQ(x.solver_evaluations, y.solver_evaluations);
      EXPECT_TRUE(SameBits(x.energy_loss_j, y.energy_loss_j));
      EXPECT_TRUE(SameBits(x.min_gap_m, y.min_gap_m));
      EXPECT_TRUE(SameBits(x.min_ttc_s, y.min_ttc_s));
    }
  }
}

TEST(CancelFlagTest, ASetFlagStopsBeforeTheNextStep) {
  Params params;
  Simulator sim(params);
  std::atomic<bool> stop{true};
  sim.set_cancel_flag(&stop);
  IterationRecord r;
  sim.Run(Algorithm::kTKED, 1.0, 7, 0, &r);
  EXPECT_TRUE(sim.cancelled());
  EXPECT_EQ(r.steps, 0);
  stop = false;  // the same simulator runs normally again
  sim.Run(Algorithm::kTKED, 1.0, 7, 0, &r);
  EXPECT_FALSE(sim.cancelled());
  EXPECT_GT(r.steps, 0);
}

}  // namespace
}  // namespace simcore
