#include "study/cost_model.h"

#include <gtest/gtest.h>

namespace platoonlab::study {
namespace {

StudySpec DefaultSpec() {
  StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kDB};
  spec.mprs = {0.0, 0.5, 1.0};
  spec.iterations = 1000;
  return spec;
}

TEST(CostModel, VehicleStepsAreIterationsPointsCarsSteps) {
  const StudySpec spec = DefaultSpec();
  const CostEstimate e = EstimateCost(spec);
  EXPECT_EQ(e.max_steps, 600);  // 60 s / 0.1 s
  EXPECT_EQ(e.vehicle_steps, 1000LL * 2 * 3 * 11 * 600);
  // SD weighs 1, DB more: the weighted cost lies above the SD half twice.
  EXPECT_GT(e.weighted_cost, static_cast<double>(e.vehicle_steps));
  EXPECT_TRUE(CheckCost(e, CostLimits{}).empty());
}

TEST(CostModel, TkedGrowsWithItsTables) {
  simcore::Params p;
  const double base = AlgorithmWeight(simcore::Algorithm::kTKED, p);
  EXPECT_GT(base, 100 * AlgorithmWeight(simcore::Algorithm::kSD, p));
  p.tked.horizon_s = 8.0;
  p.tked.blocks = 16;
  // Measured: 3.8x the time per vehicle-step at 16x the table cells (the
  // fit gives 3.79x).
  EXPECT_GT(AlgorithmWeight(simcore::Algorithm::kTKED, p), 3.7 * base);
  EXPECT_GT(ChunkPeakBytes(simcore::Algorithm::kTKED, p, 8),
            ChunkPeakBytes(simcore::Algorithm::kTKED, simcore::Params{}, 8));
}

TEST(CostModel, LimitsNameTheParametersAndFigures) {
  StudySpec spec = DefaultSpec();
  spec.algorithms = {simcore::Algorithm::kTKED};
  spec.iterations = 10'000'000;
  spec.params.stats.energy_bin_kj = 0.06;  // 10000 bins
  spec.mprs.clear();
  for (int i = 0; i <= 100; ++i) spec.mprs.push_back(i / 100.0);
  const auto v = CheckCost(EstimateCost(spec), CostLimits{});
  ASSERT_EQ(v.size(), 2u);
  EXPECT_EQ(v[0].limit, "max_study_cost");
  EXPECT_NE(v[0].message.find("--max-study-cost"), std::string::npos);
  EXPECT_GT(v[0].predicted, v[0].allowed);
  EXPECT_EQ(v[1].limit, "max_summary_bytes");
  EXPECT_NE(v[1].parameters.find("params.stats.energy_bin_kj"),
            std::string::npos);
}

}  // namespace
}  // namespace platoonlab::study
