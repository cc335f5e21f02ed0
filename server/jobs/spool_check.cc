#include "jobs/spool_check.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "jobs/chunk.h"
#include "simcore/format.h"
#include "simcore/param_registry.h"
#include "study/config_json.h"
#include "study/study_spec.h"

namespace platoonlab::jobs::spool {
namespace {

using simcore::CrashRecord;
using simcore::IterationRecord;
using simcore::VehicleType;

std::string Num(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return simcore::FormatNumber(v);
}

class Checker {
 public:
  explicit Checker(uint64_t iteration) : iteration_(iteration) {}
  Status Bad(const std::string& what) const {
    return Status::Corruption(
        "result", "iteration " + std::to_string(iteration_) + ": " + what);
  }
  // A finite number >= 0 (or any finite when `signed_ok`).
  bool Finite(double v, bool signed_ok = false) const {
    return std::isfinite(v) && (signed_ok || v >= 0.0);
  }

 private:
  uint64_t iteration_;
};

VehicleType TypeOf(const std::string& layout, int car) {
  // Car 1 leads; cars 2..n are layout[0..n-2].
  if (car <= 1) return VehicleType::kLeader;
  return layout[static_cast<size_t>(car - 2)] == 'I' ? VehicleType::kICV
                                                     : VehicleType::kHV;
}

Status CheckOne(const IterationRecord& r, uint64_t expected, int n) {
  const Checker c(r.iteration);
  if (r.iteration != expected) {
    return Status::Corruption(
        "result", "iteration " + std::to_string(r.iteration) + " where " +
                      std::to_string(expected) +
                      " belongs (outside the chunk)");
  }
  if (static_cast<int64_t>(r.layout.size()) != n - 1) {
    return c.Bad("layout of " + std::to_string(r.layout.size()) +
                 " cars in a platoon of " + std::to_string(n));
  }
  for (char l : r.layout) {
    if (l != 'H' && l != 'I') return c.Bad("layout letter not H or I");
  }
  if (!c.Finite(r.energy_loss_j))
    return c.Bad("energy_loss_j " + Num(r.energy_loss_j) +
                 " is not finite >= 0");
  if (!std::isfinite(r.min_gap_m))
    return c.Bad("min_gap_m " + Num(r.min_gap_m) + " is not finite");
  if (std::isnan(r.min_ttc_s) || r.min_ttc_s < 0 ||
      r.min_ttc_s == -std::numeric_limits<double>::infinity())
    return c.Bad("min_ttc_s " + Num(r.min_ttc_s) + " is not >= 0");
  if (r.steps < 0 || r.contacts < 0 || r.solver_solves < 0 ||
      r.solver_fallbacks < 0 || r.solver_evaluations < 0)
    return c.Bad("a negative count");
  if (r.crashes < 0 || r.crashes > n - 1) {
    return c.Bad("crashes " + std::to_string(r.crashes) + " outside 0.." +
                 std::to_string(n - 1));
  }
  if (static_cast<int64_t>(r.crash_records.size()) != r.crashes) {
    return c.Bad(std::to_string(r.crash_records.size()) +
                 " crash rows for crashes " + std::to_string(r.crashes));
  }
  if (r.contacts < r.crashes) return c.Bad("fewer contacts than crashes");
  std::set<int> cars;
  double energy = 0.0;
  for (const CrashRecord& k : r.crash_records) {
    if (k.car < 2 || k.car > n) {
      return c.Bad("crash of car " + std::to_string(k.car) +
                   " outside the platoon (2.." + std::to_string(n) + ")");
    }
    if (!cars.insert(k.car).second)
      return c.Bad("crash row of car " + std::to_string(k.car) + " twice");
    if (!c.Finite(k.time_s) || !c.Finite(k.impact_speed_mps, true) ||
        !c.Finite(k.energy_loss_j)) {
      return c.Bad("crash of car " + std::to_string(k.car) +
                   ": time, impact speed or energy not finite (" +
                   Num(k.time_s) + ", " + Num(k.impact_speed_mps) + ", " +
                   Num(k.energy_loss_j) + ")");
    }
    if (k.striker_type != TypeOf(r.layout, k.car) ||
        k.struck_type != TypeOf(r.layout, k.car - 1)) {
      return c.Bad("crash of car " + std::to_string(k.car) +
                   ": vehicle types differ from the layout");
    }
    energy += k.energy_loss_j;
  }
  // The simulation sums the same values in the same order.
  if (std::fabs(energy - r.energy_loss_j) >
      1e-9 * std::max(1.0, std::fabs(energy))) {
    return c.Bad("energy_loss_j " + Num(r.energy_loss_j) +
                 " is not the sum of its crashes (" + Num(energy) + ")");
  }
  return Status::Ok();
}

}  // namespace

Status CheckRecords(const std::vector<IterationRecord>& records, int64_t first,
                    int64_t count, int n_vehicles) {
  if (static_cast<int64_t>(records.size()) != count) {
    return Status::Corruption("result", std::to_string(records.size()) +
                                            " records for a chunk of " +
                                            std::to_string(count));
  }
  for (int64_t i = 0; i < count; ++i) {
    Status s = CheckOne(records[static_cast<size_t>(i)],
                        static_cast<uint64_t>(first + i), n_vehicles);
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Status CheckTask(const Task& task, simcore::Params* params) {
  simcore::Params p;
  Status s;
  try {
    s = study::ApplyStoredConfig(nlohmann::json::parse(task.config_json),
                                 "config", &p);
  } catch (const nlohmann::json::exception&) {
    s = Status::InvalidArgument("config", "unreadable");
  }
  if (!s.ok()) return s;
  s = simcore::ValidateParams(p);
  if (!s.ok())
    return Status::InvalidArgument("config." + s.field(), s.message());
  s = study::CheckSeed(task.seed, "seed");
  if (!s.ok()) return s;
  if (task.study_id < 1)
    return Status::InvalidArgument(
        "study", std::to_string(task.study_id) + " is not a study id (>= 1)");
  for (size_t i = 0; i < task.chunks.size(); ++i) {
    const TaskChunk& c = task.chunks[i];
    const std::string field = "chunks[" + std::to_string(i) + "]";
    s = study::CheckMprList({c.mpr}, field + ".mpr");
    if (!s.ok()) return s;
    const int64_t size = ChunkSizeFor(c.algorithm);
    if (c.count < 1 || c.count > size) {
      return Status::InvalidArgument(
          field + ".count",
          std::to_string(c.count) + " is outside the valid range [1, " +
              std::to_string(size) + "] (" +
              simcore::AlgorithmName(c.algorithm) + "'s chunk size)");
    }
    if (c.first < 0 || c.first > study::kMaxIterationsPerPoint - c.count) {
      return Status::InvalidArgument(
          field + ".first",
          std::to_string(c.first) + " is outside the valid range [0, " +
              std::to_string(study::kMaxIterationsPerPoint - c.count) + "]");
    }
    if (c.mpr_index < 0 || c.mpr_index > c.point_index)
      return Status::InvalidArgument(
          field + ".mpr_index",
          std::to_string(c.mpr_index) + " is not within the study's points");
  }
  *params = p;
  return Status::Ok();
}

}  // namespace platoonlab::jobs::spool
