#include <gtest/gtest.h>

#include "simcore/simulation.h"

namespace simcore {
namespace {

TEST(SmokeTest, AllHvPlatoonRuns) {
  Params p;
  IterationRecord r = RunIteration(p, Algorithm::kSD, 0.0, 42, 0);
  EXPECT_EQ(r.layout.size(), 10u);
  EXPECT_GT(r.steps, 0);
}

}  // namespace
}  // namespace simcore
