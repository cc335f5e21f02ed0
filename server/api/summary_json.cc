#include "api/summary_json.h"

#include <cmath>

namespace platoonlab::api {
namespace {

Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
Json Optional(const std::optional<double>& v) {
  return v ? Number(*v) : Json(nullptr);
}
Json Pair(double lo, double hi) {
  return Json::array({Number(lo), Number(hi)});
}

}  // namespace

Json PointToJson(const simcore::SummaryPoint& p, const SweepValues& sweep) {
  Json j = Json::object();
  j["algorithm"] = simcore::AlgorithmName(p.algorithm);
  j["mpr"] = p.mpr;
  if (!sweep.empty()) {
    Json values = Json::object();
    for (const auto& [key, value] : sweep) values[key] = value;
    j["sweep"] = std::move(values);
  }
  j["iterations"] = p.iterations;
  j["crashes"] = p.crashes;
  j["crash_rate"] = Number(p.crash_rate);
  j["crash_rate_ci95"] = Pair(p.crash_rate_ci95.lo, p.crash_rate_ci95.hi);
  j["any_crash_probability"] = Number(p.any_crash_probability);
  j["mean_crashes_per_iteration"] = Number(p.mean_crashes_per_iteration);
  j["energy_loss_per_crash_kj"] = {
      {"mean", Optional(p.energy_per_crash_mean_kj)},
      {"median", Optional(p.energy_per_crash_median_kj)},
      {"p95", Optional(p.energy_per_crash_p95_kj)}};
  j["mean_energy_loss_per_iteration_kj"] =
      Number(p.mean_energy_loss_per_iteration_kj);
  Json by_car = Json::array();
  for (const simcore::CarStats& c : p.by_car) {
    by_car.push_back({{"car", c.car},
                      {"crashes", c.crashes},
                      {"probability", Number(c.probability)},
                      {"ci95", Pair(c.ci95.lo, c.ci95.hi)}});
  }
  j["by_car"] = std::move(by_car);
  Json edges = Json::array();
  for (double e : p.energy_histogram_edges_kj) edges.push_back(Number(e));
  j["energy_histogram"] = {{"edges_kj", std::move(edges)},
                           {"counts", p.energy_histogram_counts}};
  j["min_gap_m"] = {{"mean", Optional(p.min_gap_mean_m)},
                    {"p5", Optional(p.min_gap_p5_m)}};
  j["min_ttc_s"] = {{"median", Optional(p.min_ttc_median_s)},
                    {"p5", Optional(p.min_ttc_p5_s)}};
  j["solver_solves"] = p.solver_solves;
  j["solver_fallbacks"] = p.solver_fallbacks;
  j["solver_evaluations"] = p.solver_evaluations;
  j["mean_steps_per_iteration"] =
      p.iterations ? Number(static_cast<double>(p.steps) /
                            static_cast<double>(p.iterations))
                   : Json(nullptr);
  return j;
}

Json SummaryToJson(int64_t seed, const simcore::Params& params,
                   const std::vector<simcore::SummaryPoint>& points,
                   bool partial, const std::vector<SweepValues>* sweep) {
  Json doc = Json::object();
  doc["schema"] = kSummarySchema;
  doc["seed"] = seed;
  if (partial) doc["partial"] = true;
  doc["config"] = study::ConfigToJson(params);
  Json pts = Json::array();
  for (size_t i = 0; i < points.size(); ++i) {
    pts.push_back(sweep && i < sweep->size()
                      ? PointToJson(points[i], (*sweep)[i])
                      : PointToJson(points[i]));
  }
  doc["points"] = std::move(pts);
  return doc;
}

std::string SummaryText(int64_t seed, const simcore::Params& params,
                        const std::vector<simcore::SummaryPoint>& points,
                        bool partial, const std::vector<SweepValues>* sweep) {
  return SummaryToJson(seed, params, points, partial, sweep).dump(2) + "\n";
}

}  // namespace platoonlab::api
