// The summary document (api/summary_json, "platoonlab.summary/1") from random
// simcore records aggregated as a study aggregates them
// (simcore::PointAggregator). Besides not crashing: the text is JSON with
// every point, counts add up to the records given, every finite number reads
// back bit for bit and every other one is null.
#include <fuzzer/FuzzedDataProvider.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "api/summary_json.h"
#include "fuzz_check.h"
#include "random_records.h"
#include "simcore/param_registry.h"
#include "simcore/stats.h"

using namespace platoonlab;

namespace {

// A finite value is written as itself, any other one as null.
void CheckNumber(const api::Json& j, double v) {
  if (std::isfinite(v)) {
    FUZZ_CHECK(j.is_number() && j.get<double>() == v);
  } else {
    FUZZ_CHECK(j.is_null());
  }
}

void CheckOptional(const api::Json& j, const std::optional<double>& v) {
  if (v) {
    CheckNumber(j, *v);
  } else {
    FUZZ_CHECK(j.is_null());
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FuzzedDataProvider in(data, size);
  simcore::Params params;
  params.platoon.n_vehicles = in.ConsumeIntegralInRange<int>(2, 40);
  // Up to 1,000 histogram bins (the registry allows 10,000: the same code,
  // ten times slower per input).
  params.stats.energy_bin_kj = in.ConsumeFloatingPointInRange<double>(5, 500);
  params.stats.energy_max_kj = in.ConsumeFloatingPointInRange<double>(1, 5000);
  if (!simcore::ValidateParams(params).ok()) return 0;
  const int64_t seed = in.ConsumeIntegral<int64_t>();
  const bool partial = in.ConsumeBool();

  std::vector<simcore::SummaryPoint> points;
  std::vector<uint64_t> crash_records;
  const int n_points = in.ConsumeIntegralInRange<int>(0, 4);
  for (int p = 0; p < n_points; ++p) {
    const auto algorithm = simcore::kAlgorithms[in.ConsumeIntegralInRange<int>(
        0, std::size(simcore::kAlgorithms) - 1)];
    simcore::PointAggregator agg(params, algorithm,
                                 in.ConsumeProbability<double>());
    const int n = in.ConsumeIntegralInRange<int>(0, 32);
    uint64_t crashes = 0;
    for (int i = 0; i < n; ++i) {
      simcore::IterationRecord r =
          fuzz::AnyIteration(in, params.platoon.n_vehicles, 6);
      crashes += r.crash_records.size();
      agg.Add(r);
    }
    FUZZ_CHECK(agg.iterations() == static_cast<uint64_t>(n));
    points.push_back(agg.Finish());
    crash_records.push_back(crashes);
  }

  const std::string text = api::SummaryText(seed, params, points, partial);
  FUZZ_CHECK(!text.empty() && text.back() == '\n');
  const api::Json doc = api::Json::parse(text);  // throws (a crash) if not JSON
  FUZZ_CHECK(doc["schema"] == api::kSummarySchema);
  FUZZ_CHECK(doc["seed"].get<int64_t>() == seed);
  FUZZ_CHECK(doc.contains("partial") == partial);
  FUZZ_CHECK(doc["points"].size() == points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const simcore::SummaryPoint& p = points[i];
    const api::Json& j = doc["points"][i];
    FUZZ_CHECK(j["algorithm"] == simcore::AlgorithmName(p.algorithm));
    FUZZ_CHECK(j["iterations"].get<uint64_t>() == p.iterations);
    FUZZ_CHECK(j["crashes"].get<uint64_t>() == p.crashes);
    CheckNumber(j["crash_rate"], p.crash_rate);
    CheckNumber(j["crash_rate_ci95"][0], p.crash_rate_ci95.lo);
    CheckNumber(j["crash_rate_ci95"][1], p.crash_rate_ci95.hi);
    CheckNumber(j["any_crash_probability"], p.any_crash_probability);
    CheckNumber(j["mean_energy_loss_per_iteration_kj"],
                p.mean_energy_loss_per_iteration_kj);
    CheckOptional(j["energy_loss_per_crash_kj"]["median"],
                  p.energy_per_crash_median_kj);
    CheckOptional(j["energy_loss_per_crash_kj"]["p95"],
                  p.energy_per_crash_p95_kj);
    CheckOptional(j["min_gap_m"]["mean"], p.min_gap_mean_m);
    CheckOptional(j["min_ttc_s"]["p5"], p.min_ttc_p5_s);
    // Every recorded crash is in one histogram bin and at one car.
    uint64_t binned = 0, by_car = 0;
    for (const auto& c : j["energy_histogram"]["counts"])
      binned += c.get<uint64_t>();
    FUZZ_CHECK(binned == crash_records[i]);
    FUZZ_CHECK(j["energy_histogram"]["edges_kj"].size() ==
               j["energy_histogram"]["counts"].size() + 1);
    FUZZ_CHECK(j["by_car"].size() ==
               static_cast<size_t>(params.platoon.n_vehicles - 1));
    for (const auto& c : j["by_car"]) {
      by_car += c["crashes"].get<uint64_t>();
      CheckNumber(c["probability"],
                  p.iterations
                      ? static_cast<double>(c["crashes"].get<uint64_t>()) /
                            static_cast<double>(p.iterations)
                      : 0.0);
    }
    FUZZ_CHECK(by_car == crash_records[i]);
  }
  return 0;
}
