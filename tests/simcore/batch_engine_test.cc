// The batched engine (simcore/engine.h) against the scalar reference: every
// field of every iteration and crash record bit-equal, over the readings and
// parameter corners of docs/model.md section 12, the scenarios the kernels
// model, many seeds, and every instruction-set path this CPU has; and the gate
// (BatchedEngineRuns) that sends everything else to the scalar path.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "simcore/catalogue.h"
#include "simcore/engine.h"
#include "simcore/param_registry.h"
#include "simcore/record_schema.h"
#include "simcore/simulation.h"

namespace simcore {
namespace {

using Sets = std::vector<std::pair<std::string, std::string>>;

Params Make(const Sets& sets) {
  Params p;
  for (const auto& [key, value] : sets) {
    const Status s = SetParamFromText(p, key, value);
    EXPECT_TRUE(s.ok()) << key << "=" << value << ": " << s.ToString();
  }
  EXPECT_TRUE(ValidateParams(p).ok()) << ValidateParams(p).ToString();
  return p;
}

// Bit-equal, NaN and signed zero included.
template <typename T>
bool Same(const T& a, const T& b) {
  if constexpr (std::is_same_v<T, double>) {
    return std::memcmp(&a, &b, sizeof a) == 0;
  } else {
    return a == b;
  }
}

template <typename Fields, typename Record>
void ExpectSameFields(const Fields& fields, const Record& want,
                      const Record& got, const std::string& where) {
  ForEachField(fields, [&](const auto& f) {
    EXPECT_TRUE(Same(want.*f.member, got.*f.member))
        << where << ": field " << f.name;
  });
}

void ExpectSameRecord(const IterationRecord& want, const IterationRecord& got,
                      const std::string& where) {
  EXPECT_EQ(want.iteration, got.iteration) << where;
  ExpectSameFields(IterationFields(), want, got, where);
  ASSERT_EQ(want.crash_records.size(), got.crash_records.size()) << where;
  for (size_t c = 0; c < want.crash_records.size(); ++c) {
    ExpectSameFields(CrashFields(), want.crash_records[c], got.crash_records[c],
                     where + " crash " + std::to_string(c));
  }
}

// Runs `iterations` iterations of each batched algorithm at each MPR, scalar
// and batched on every path, and compares. Returns the crashes seen (so that
// a case can insist that its collisions were exercised).
// The iterations whose safety measures were exercised (a TET above 0 and a
// finite MTTC), summed over every Compare: the test insists on some.
int g_ssm_seen = 0;

int Compare(const Sets& sets, uint64_t seed, int iterations,
            const std::vector<double>& mprs) {
  const Params params = Make(sets);
  EXPECT_TRUE(BatchedEngineRuns(params, Algorithm::kSD));
  std::string label;
  for (const auto& [k, v] : sets) label += k + "=" + v + " ";
  int crashes = 0;
  for (const AlgorithmInfo& info : AlgorithmCatalogue()) {
    if (!BatchedEngineRuns(params, info.algorithm)) continue;
    for (double mpr : mprs) {
      Simulator scalar(params);
      std::vector<IterationRecord> want(iterations);
      for (int i = 0; i < iterations; ++i) {
        scalar.Run(info.algorithm, mpr, seed, static_cast<uint64_t>(i),
                   &want[i]);
        crashes += want[i].crashes;
        g_ssm_seen += want[i].tet_s > 0.0 && want[i].mttc_min_s < 1e300 &&
                      want[i].drac_max_mps2 > 0.0;
      }
      for (SimdPath path : SupportedSimdPaths()) {
        EXPECT_TRUE(SetSimdPath(path).ok());
        Simulator batched(params);
        std::vector<IterationRecord> got(iterations);
        batched.RunBatch(info.algorithm, mpr, seed, 0, iterations, got.data());
        for (int i = 0; i < iterations; ++i) {
          ExpectSameRecord(want[i], got[i],
                           label + info.name + " mpr " + std::to_string(mpr) +
                               " " + SimdPathName(path) + " iteration " +
                               std::to_string(i));
        }
      }
    }
  }
  EXPECT_TRUE(SetSimdPath(SupportedSimdPaths().back()).ok());
  return crashes;
}

const std::vector<double> kMprs = {0.0, 0.3, 0.5, 1.0};

TEST(BatchEngineTest, CataloguesBatchedRowsAndFallsBackForOthers) {
  const Params p;
  EXPECT_TRUE(BatchedEngineRuns(p, Algorithm::kDB));
  EXPECT_TRUE(BatchedEngineRuns(p, Algorithm::kSD));
  EXPECT_TRUE(BatchedEngineRuns(p, Algorithm::kSMC));
  EXPECT_FALSE(BatchedEngineRuns(p, Algorithm::kTKED));
  for (const AlgorithmInfo& info : AlgorithmCatalogue()) {
    EXPECT_EQ(BatchedEngineRuns(p, info.algorithm),
              info.batch_kernels != nullptr)
        << info.name;
  }
  // A row without a batched kernel still runs through RunBatch: the scalar
  // path, the same records.
  Params small = Make({{"tked.horizon_s", "0.5"}, {"time.t_max_s", "3"}});
  Simulator a(small), b(small);
  std::vector<IterationRecord> want(3), got(3);
  for (int i = 0; i < 3; ++i) a.Run(Algorithm::kTKED, 0.5, 7, 10 + i, &want[i]);
  b.RunBatch(Algorithm::kTKED, 0.5, 7, 10, 3, got.data());
  for (int i = 0; i < 3; ++i) ExpectSameRecord(want[i], got[i], "TKED");
}

TEST(BatchEngineTest, EveryPathHasItsNameAndSse2IsAlwaysThere) {
  const std::vector<SimdPath> paths = SupportedSimdPaths();
  ASSERT_FALSE(paths.empty());
  EXPECT_EQ(paths.front(), SimdPath::kSse2);
  EXPECT_NE(SupportedSimdPathNames().find("sse2"), std::string::npos);
}

TEST(BatchEngineTest, DefaultPathIsTheWidestAndScalarWithoutAvx2) {
  // The choice is a function of the CPU's features alone: AVX-512, else AVX2,
  // else none - the scalar reference, not the SSE2 kernels (slower than it).
  CpuFeatures cpu;
  cpu.sse2 = true;
  EXPECT_FALSE(DefaultSimdPath(cpu).has_value());
  EXPECT_FALSE(DefaultSimdPath(CpuFeatures{}).has_value());
  cpu.avx2 = true;
  EXPECT_EQ(DefaultSimdPath(cpu), SimdPath::kAvx2);
  cpu.avx512 = true;
  EXPECT_EQ(DefaultSimdPath(cpu), SimdPath::kAvx512);
  // This CPU: the default follows its features; sse2 is still forced.
  ASSERT_EQ(unsetenv(kSimdEnv), 0);
  ASSERT_TRUE(SelectSimdPathFromEnvironment().ok());
  const std::optional<SimdPath> def = DefaultSimdPath(ThisCpuFeatures());
  EXPECT_EQ(ActiveSimdPath(), def);
  EXPECT_EQ(ActiveEngineName(),
            def ? std::string("batched on the ") + SimdPathName(*def) + " path"
                : std::string("scalar (no AVX2)"));
  ASSERT_EQ(setenv(kSimdEnv, "sse2", 1), 0);
  EXPECT_TRUE(SelectSimdPathFromEnvironment().ok());
  EXPECT_EQ(ActiveSimdPath(), SimdPath::kSse2);
  EXPECT_EQ(ActiveEngineName(), "batched on the sse2 path");
  ASSERT_EQ(unsetenv(kSimdEnv), 0);
  ASSERT_TRUE(SelectSimdPathFromEnvironment().ok());
  EXPECT_EQ(ActiveSimdPath(), def);
}

TEST(BatchEngineTest, DefaultReadingsManySeeds) {
  int crashes = 0;
  for (uint64_t seed :
       {1ull, 42ull, 977ull, 123456789ull, 7ull, 31337ull, 4242ull, 99ull}) {
    crashes += Compare({}, seed, 37, kMprs);  // 37: two full batches and 5
  }
  EXPECT_GT(crashes, 50);
  EXPECT_GT(g_ssm_seen, 50);
}

TEST(BatchEngineTest, RefilledLanesKeepIterationOrder) {
  // Far more iterations than lanes, of lengths that differ (DB's crashes end
  // early, SD's stops late): every lane is refilled many times, and each
  // record lands in its iteration's slot.
  EXPECT_GT(Compare({}, 2026, 300, {0.0, 0.5, 1.0}), 0);
}

TEST(BatchEngineTest, ScenariosTheKernelsModel) {
  // The platoon's draws are the lanes' data: every placement, a mixed fleet,
  // the normal initial speed, and the safety measures' own parameters.
  for (const Sets& sets : std::vector<Sets>{
           {{"icv.placement", "front"}},
           {{"icv.placement", "back"}},
           {{"icv.placement", "spread"}},
           {{"icv.placement", "clustered"}},
           {{"icv.placement", "explicit"},
            {"icv.positions", "11,3,7,2,5,9,4,6,8,10"}},
           {{"fleet.truck_share", "0.3"}, {"fleet.bus_share", "0.2"}},
           {{"fleet.truck_share", "0.5"}, {"hv.reaction", "delayed"}},
           {{"platoon.v0_distribution", "normal"}},
           {{"ssm.ttc_threshold_s", "1.5"}, {"ssm.injury_shape", "2"}},
       }) {
    EXPECT_GT(Compare(sets, 11, 21, kMprs), 0);
  }
}

TEST(BatchEngineTest, GateSendsUnmodelledConfigurationsToTheScalarPath) {
  // What the kernels do not model runs the scalar reference, through
  // RunBatch, with the same records as Run.
  for (const Sets& sets : std::vector<Sets>{
           {{"hv.model", "idm"}},
           {{"hv.model", "gipps"}},
           {{"hv.model", "ovm"}},
           {{"lead.manoeuvre", "pulse"}},
           {{"lead.manoeuvre", "slow_to"}},
           {{"v2v.latency", "uniform"}},
           {{"v2v.loss", "bernoulli"}, {"v2v.loss_p", "0.3"}},
       }) {
    const Params p = Make(sets);
    EXPECT_FALSE(BatchedEngineRuns(p, Algorithm::kSD)) << sets[0].first;
    for (Algorithm alg : {Algorithm::kDB, Algorithm::kSD, Algorithm::kSMC}) {
      EXPECT_FALSE(BatchedEngineRuns(p, alg));
      Simulator a(p), b(p);
      std::vector<IterationRecord> want(5), got(5);
      for (int i = 0; i < 5; ++i) a.Run(alg, 0.5, 3, 20 + i, &want[i]);
      b.RunBatch(alg, 0.5, 3, 20, 5, got.data());
      for (int i = 0; i < 5; ++i)
        ExpectSameRecord(want[i], got[i], sets[0].first);
    }
  }
}

TEST(BatchEngineTest, APointWhoseLanesWouldHoldMoreThanTheBoundRunsScalar) {
  // A long HV reaction at a small dt: 16 lanes of delayed speeds would be
  // 20 cars x 16 lanes x 2,001 slots x 8 B = 5.1 MB, past kMaxBatchStateBytes;
  // the scalar reference holds one lane's, with the same records.
  const Params small = Make({});
  EXPECT_LT(BatchStateBytes(small), kMaxBatchStateBytes);
  EXPECT_TRUE(BatchedEngineRuns(small, Algorithm::kSD));
  const Params p = Make({{"hv.reaction", "delayed"},
                         {"time.dt_s", "0.005"},
                         {"hv.reaction_time_s.max", "10"},
                         {"platoon.n_vehicles", "20"}});
  EXPECT_GT(BatchStateBytes(p), kMaxBatchStateBytes);
  EXPECT_GT(BatchStateBytes(p), size_t{20} * 16 * 2001 * 8);
  for (Algorithm alg : {Algorithm::kDB, Algorithm::kSD, Algorithm::kSMC}) {
    EXPECT_FALSE(BatchedEngineRuns(p, alg));
    Simulator a(p), b(p);
    std::vector<IterationRecord> want(3), got(3);
    for (int i = 0; i < 3; ++i) a.Run(alg, 0.5, 3, 40 + i, &want[i]);
    b.RunBatch(alg, 0.5, 3, 40, 3, got.data());
    for (int i = 0; i < 3; ++i)
      ExpectSameRecord(want[i], got[i], "long history");
  }
}

TEST(BatchEngineTest, Readings) {
  for (const Sets& sets : std::vector<Sets>{
           {{"hv.brake_lights", "actual"}},
           {{"hv.reaction", "delayed"}},
           {{"hv.looming_threshold_radps", "0.05"}},
           {{"hv.looming_threshold_radps", "0.2"},
            {"hv.brake_lights", "actual"}},
       }) {
    EXPECT_GT(Compare(sets, 5, 21, kMprs), 0);
  }
}

TEST(BatchEngineTest, TimeStepCorners) {
  Compare({{"time.dt_s", "0.001"}}, 3, 4, {0.0, 0.5, 1.0});
  Compare({{"time.dt_s", "0.45"}}, 3, 19, kMprs);
  Compare({{"time.dt_s", "1"}, {"kinematics.tau_s", "2"}, {"tked.blocks", "2"}},
          3, 19, kMprs);
}

TEST(BatchEngineTest, PlatoonSizeCorners) {
  Compare({{"platoon.n_vehicles", "2"}}, 8, 40, kMprs);
  EXPECT_GT(Compare({{"platoon.n_vehicles", "64"}}, 8, 17, kMprs), 0);
}

TEST(BatchEngineTest, RestitutionAndCommDelayCorners) {
  EXPECT_GT(Compare({{"crash.restitution", "1"}}, 9, 19, kMprs), 0);
  EXPECT_GT(Compare({{"crash.restitution", "0"}}, 9, 19, kMprs), 0);
  Compare({{"icv.comm_delay_steps", "0"}}, 9, 19, kMprs);
  Compare({{"icv.comm_delay_steps", "50"}}, 9, 19, kMprs);
  Compare({{"icv.comm_delay_steps", "50"}, {"hv.reaction", "delayed"}}, 9, 19,
          kMprs);
}

TEST(BatchEngineTest, RunBatchFromAnyFirstIteration) {
  // A chunk starting mid-point, of a length that is no multiple of the lanes.
  const Params p;
  Simulator a(p), b(p);
  std::vector<IterationRecord> want(23), got(23);
  for (int i = 0; i < 23; ++i)
    a.Run(Algorithm::kSD, 0.5, 42, 1000 + i, &want[i]);
  b.RunBatch(Algorithm::kSD, 0.5, 42, 1000, 23, got.data());
  for (int i = 0; i < 23; ++i) ExpectSameRecord(want[i], got[i], "SD");
}

TEST(BatchEngineTest, CancelStopsTheBatch) {
  const Params p;
  std::atomic<bool> stop{true};
  Simulator sim(p);
  sim.set_cancel_flag(&stop);
  std::vector<IterationRecord> out(16);
  sim.RunBatch(Algorithm::kSD, 0.5, 42, 0, 16, out.data());
  EXPECT_TRUE(sim.cancelled());
  stop = false;
  sim.RunBatch(Algorithm::kSD, 0.5, 42, 0, 16, out.data());
  EXPECT_FALSE(sim.cancelled());
}

}  // namespace
}  // namespace simcore
