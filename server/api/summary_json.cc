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

Json Measure(const simcore::MeasureStats& m) {
  return {{"n", m.n},
          {"mean", Optional(m.mean)},
          {"ci95", m.ci95 ? Pair(m.ci95->lo, m.ci95->hi) : Json(nullptr)},
          {"p5", Optional(m.p5)},
          {"median", Optional(m.median)},
          {"p95", Optional(m.p95)}};
}

// What a point's records say of the measures: all recorded, none (stored
// before migrations/0007), or some.
const char* Recorded(uint64_t recorded, uint64_t unrecorded) {
  if (unrecorded == 0) return "recorded";
  return recorded == 0 ? "not_recorded" : "partly_recorded";
}

}  // namespace

Json SsmPointToJson(const simcore::SsmPointStats& m) {
  Json j = Json::object();
  j["status"] = Recorded(m.recorded_iterations, m.unrecorded_iterations);
  if (m.unrecorded_iterations > 0) {
    j["note"] =
        "records stored before the surrogate safety measures existed "
        "(migration 0007) have them empty (null); they are left out here";
  }
  j["recorded_iterations"] = m.recorded_iterations;
  j["unrecorded_iterations"] = m.unrecorded_iterations;
  j["tet_s"] = Measure(m.tet_s);
  j["tit_s2"] = Measure(m.tit_s2);
  j["drac_max_mps2"] = Measure(m.drac_max_mps2);
  j["drac_conflict_probability"] = m.recorded_iterations
                                       ? Number(m.drac_conflict_probability)
                                       : Json(nullptr);
  j["drac_conflict_ci95"] =
      m.recorded_iterations
          ? Pair(m.drac_conflict_ci95.lo, m.drac_conflict_ci95.hi)
          : Json(nullptr);
  j["mttc_min_s"] = Measure(m.mttc_min_s);
  j["mttc_none"] = m.mttc_none;
  j["recorded_crashes"] = m.recorded_crashes;
  j["unrecorded_crashes"] = m.unrecorded_crashes;
  j["delta_v_front_mps"] = Measure(m.delta_v_front_mps);
  j["delta_v_rear_mps"] = Measure(m.delta_v_rear_mps);
  j["injury_risk"] = Measure(m.injury_risk);
  Json by_car = Json::array();
  for (const simcore::SsmPointStats::Car& c : m.by_car) {
    by_car.push_back({{"car", c.car},
                      {"delta_v_front_mps", Measure(c.delta_v_front_mps)},
                      {"delta_v_rear_mps", Measure(c.delta_v_rear_mps)},
                      {"injury_risk", Measure(c.injury_risk)}});
  }
  j["by_car"] = std::move(by_car);
  return j;
}

Json PointToJson(const simcore::SummaryPoint& p, int schema,
                 const SweepValues& sweep) {
  Json j = Json::object();
  j["algorithm"] = simcore::AlgorithmName(p.algorithm);
  j["mpr"] = p.mpr;
  if (!sweep.empty()) {
    Json values = Json::object();
    for (const auto& [key, value] : sweep)
      values[key] = study::SweepValueJson(key, value);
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
  if (schema >= 2) j["ssm"] = SsmPointToJson(p.ssm);
  return j;
}

Json SummaryToJson(int64_t seed, const simcore::Params& params,
                   const std::vector<simcore::SummaryPoint>& points,
                   bool partial, int schema,
                   const std::vector<SweepValues>* sweep) {
  Json doc = Json::object();
  doc["schema"] = schema >= 2 ? kSummarySchema2 : kSummarySchema;
  doc["seed"] = seed;
  if (partial) doc["partial"] = true;
  doc["config"] = study::ConfigToJson(params);
  if (schema >= 2) {
    // The measures' parameters, also at their defaults (which the config
    // leaves out).
    doc["ssm_params"] = {
        {"ttc_threshold_s", params.ssm.ttc_threshold_s},
        {"drac_threshold_mps2", params.ssm.drac_threshold_mps2},
        {"injury_dv50_mps", params.ssm.injury_dv50_mps},
        {"injury_shape", params.ssm.injury_shape}};
  }
  Json pts = Json::array();
  for (size_t i = 0; i < points.size(); ++i) {
    pts.push_back(sweep && i < sweep->size()
                      ? PointToJson(points[i], schema, (*sweep)[i])
                      : PointToJson(points[i], schema));
  }
  doc["points"] = std::move(pts);
  return doc;
}

std::string SummaryText(int64_t seed, const simcore::Params& params,
                        const std::vector<simcore::SummaryPoint>& points,
                        bool partial, int schema,
                        const std::vector<SweepValues>* sweep) {
  return SummaryToJson(seed, params, points, partial, schema, sweep).dump(2) +
         "\n";
}

}  // namespace platoonlab::api
