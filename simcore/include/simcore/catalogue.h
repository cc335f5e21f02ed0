// The catalogues of the model's pluggable parts: one row per ICV algorithm
// and one per human driver model. Every place that lists algorithms or driver
// models reads these tables (GET /api/v1/algorithms, `platoonlab algorithms`,
// the OpenAPI enums, the cost model, chunk and Slurm task sizes, the
// reproduction report, the hv.model choices); tests/check_catalogue.sh fails
// when a switch over algorithms or a hard-coded list of them appears
// elsewhere. Adding a controller: docs/architecture.md.
#ifndef SIMCORE_CATALOGUE_H_
#define SIMCORE_CATALOGUE_H_

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "simcore/params.h"
#include "simcore/types.h"

namespace simcore {

class Controller;  // simcore/src/controller.h
class Driver;      // simcore/src/driver.h
namespace batch {
struct Kernels;  // simcore/src/batch_job.h
}

// How long one iteration runs, for the chunks a study is cut into: fast
// (per-car rules, tens of ns per vehicle-step) or slow (an optimisation per
// step, thousands of times more).
enum class ChunkSizeClass : uint8_t { kFast = 0, kSlow = 1 };
const char* ChunkSizeClassName(ChunkSizeClass size_class);  // "fast", "slow"

struct AlgorithmInfo {
  Algorithm algorithm;
  const char* name;         // "SD": the API's, the CLI's and the records' name
  const char* description;  // one line, with the paper's equations
  // The registry keys (simcore/param_registry.h) the algorithm reads beyond
  // the platoon, vehicle, time, kinematics and icv groups every car uses:
  // prefixes ("sd." = every key under sd.).
  std::span<const std::string_view> param_prefixes;
  // The controller of one simulator; `params` outlives it. Per-car rules are
  // a pure per-lane kernel (controller.h, PerLaneController).
  std::unique_ptr<Controller> (*make_controller)(const Params& params);
  // The study cost model's weight of one vehicle-step, SD = 1 (measured:
  // simcore/src/catalogue.cc says how).
  double (*cost_weight)(const Params& params);
  // Bytes the controller holds at its peak beyond the simulator's own (the
  // cost model's chunk memory bound).
  int64_t (*controller_bytes)(const Params& params);
  ChunkSizeClass chunk_size_class;
  // One of the paper's four (DB, SD, SMC, TKED), which lists, forms and the
  // reproduction put first; false for the literature's baselines.
  bool paper;
  // The batched engine's kernels of the rule (simcore/engine.h), one per
  // instruction-set path; null: the algorithm runs on the scalar path (a
  // new row works unchanged).
  const batch::Kernels* batch_kernels = nullptr;
};

// Every algorithm, in the order of their values (AlgorithmCatalogue()[i]
// describes kAlgorithms[i]).
std::span<const AlgorithmInfo> AlgorithmCatalogue();
const AlgorithmInfo& AlgorithmInfoOf(Algorithm algorithm);
// The registry keys under the row's param_prefixes, in the registry's order.
std::vector<std::string> ParamKeysOf(const AlgorithmInfo& info);

struct DriverModelInfo {
  HvModel model;
  const char* name;         // the value of hv.model: "paper"
  const char* description;  // one line
  // The HV drivers of one simulator; `params` outlives them.
  std::unique_ptr<Driver> (*make_driver)(const Params& params);
  // Bytes the drivers hold at their peak (their histories; the cost model's
  // chunk memory bound).
  int64_t (*driver_bytes)(const Params& params);
  // Whether TKED's prediction of its HV neighbours (tked.hv_prediction =
  // hv_model) follows this model's rule; false: they are predicted open loop
  // at their current acceleration (docs/tked.md section 1).
  bool tked_predicts_model;
  // What an HV's vehicle-step costs beyond the paper's driver, in the cost
  // model's units (SD = 1; measured: simcore/src/catalogue.cc says how).
  double extra_cost_weight;
};

// Every human driver model, in the order of their values.
std::span<const DriverModelInfo> DriverModelCatalogue();
const DriverModelInfo& DriverModelInfoOf(HvModel model);

}  // namespace simcore

#endif  // SIMCORE_CATALOGUE_H_
