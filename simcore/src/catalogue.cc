// The catalogues (simcore/catalogue.h): one row per ICV algorithm and one per
// human driver model. The only place that lists them.
#include "simcore/catalogue.h"

#include <algorithm>
#include <cmath>
#include <iterator>

#include "acc_controller.h"
#include "batch_job.h"
#include "cacc_ploeg_controller.h"
#include "controller.h"
#include "db_controller.h"
#include "driver.h"
#include "hv_driver.h"
#include "hv_following.h"
#include "hv_paper.h"
#include "ms_acc_controller.h"
#include "ms_cacc_controller.h"
#include "sd_controller.h"
#include "simcore/param_registry.h"
#include "smc_controller.h"
#include "tked_controller.h"

namespace simcore {
namespace {

// Cost weights per vehicle-step, SD = 1. Measured on one core with
//   build/platoonlab run --algorithms A --mpr 0.5,1 --iterations N
//       --threads 1 --json out.json
// as wall time / (sum over points of iterations x mean_steps_per_iteration x
// n_vehicles): SD 27 ns, DB 38 ns, SMC 42 ns with the default parameters. The
// weights round up (the figures vary by about 20 % between runs on a busy
// machine).
double SdWeight(const Params&) { return 1.0; }
double DbWeight(const Params&) { return 1.5; }
double SmcWeight(const Params&) { return 1.7; }

// TKED, the same way at MPR 1 (and 0.5): 4.8 us per vehicle-step at H = 20,
// blocks = 4 (the defaults); 18 us at H = 80, blocks = 16; 890 us at
// H = 10000 (dt = 1 ms, horizon 10 s), blocks = 1. An evaluation loops over
// H x blocks per ICV (the step response) and over H x the pair and gradient
// tables; the fit base + per_cell x H x (blocks + columns) passes through the
// three (97 + 0.26 H (blocks + 11.5) SD-steps); the constants below round it
// up by 15 %. Beyond the default evaluation cap a solve may run that many
// more evaluations: the weight scales with max_evaluations / 200.
constexpr double kTkedBase = 110.0;
constexpr double kTkedPerCell = 0.3;
constexpr double kTkedColumns = 11.5;
constexpr double kTkedDefaultEvaluations = 200.0;

// H = round(horizon / dt), at least 1 (the cost model's HorizonSteps).
int64_t TkedHorizonSteps(const Params& p) {
  const double h = std::round(p.tked.horizon_s / p.time.dt_s);
  return std::max<int64_t>(1, static_cast<int64_t>(std::min(h, 1e15)));
}

double TkedWeight(const Params& p) {
  const double h = static_cast<double>(TkedHorizonSteps(p));
  const double blocks = std::max(1, p.tked.blocks);
  const double evaluations =
      std::max(1.0, static_cast<double>(p.tked.max_evaluations) /
                        kTkedDefaultEvaluations);
  return (kTkedBase + kTkedPerCell * h * (blocks + kTkedColumns)) * evaluations;
}

// The literature's controllers, measured the same way, twice each with N =
// 1000 beside SD, under a load average of ~20 on the shared 2-core machine
// (ns per vehicle-step, the two runs): SD 81, 74; ACC 130, 97; CACC_PATH 103,
// 98; CACC_PLOEG 99, 142; MS_ACC 98, 125; MS_CACC 174, 195. The weights are
// the mean over SD's, rounded up (CACC_PATH is SMC's kernel: SMC's weight).
double AccWeight(const Params&) { return 1.5; }
double CaccPathWeight(const Params&) { return 1.7; }
double CaccPloegWeight(const Params&) { return 1.7; }
double MsAccWeight(const Params&) { return 1.6; }
double MsCaccWeight(const Params&) { return 2.5; }

int64_t NoBytes(const Params&) { return 0; }

// The stateful kernels' per-car state (StatefulLaneController).
template <typename State>
int64_t StateBytes(const Params& p) {
  return static_cast<int64_t>(sizeof(State)) * p.platoon.n_vehicles;
}

int64_t TkedBytes(const Params& p) {
  // tked_problem.h: six (H + 1) x cols tables (cols <= n), two H x m
  // scratch tables (m <= n - 1), the H x blocks step response; the plan
  // (n x blocks) and NLopt's storage for the largest problem (dimension
  // m x blocks; L-BFGS keeps 2 x lbfgs_memory vectors, the others a few).
  const int64_t n = p.platoon.n_vehicles;
  const int64_t h = TkedHorizonSteps(p);
  const int64_t b = p.tked.blocks;
  const int64_t dim = (n - 1) * b;
  int64_t bytes = 8 * (6 * (h + 1) * n + 2 * h * (n - 1) + h * (b + 1) + n * b);
  bytes += 8 * dim * (2 * p.tked.lbfgs_memory + 16);
  // One nlopt::opt per dimension used (each holds a few dim-vectors).
  bytes += 8 * 8 * b * (n - 1) * n / 2;
  return bytes;
}

// The batched engine's kernels (batch_kernel.h), by path.
constexpr batch::Kernels kDbBatch{
    {&batch::DbKernelSse2, &batch::DbKernelAvx2, &batch::DbKernelAvx512}};
constexpr batch::Kernels kSdBatch{
    {&batch::SdKernelSse2, &batch::SdKernelAvx2, &batch::SdKernelAvx512}};
constexpr batch::Kernels kSmcBatch{
    {&batch::SmcKernelSse2, &batch::SmcKernelAvx2, &batch::SmcKernelAvx512}};

constexpr std::string_view kSdParams[] = {"sd."};
constexpr std::string_view kSmcParams[] = {"smc."};
constexpr std::string_view kTkedParams[] = {"tked.", "sd."};  // SD: fallback
constexpr std::string_view kAccParams[] = {"acc."};
constexpr std::string_view kCaccPathParams[] = {"cacc_path."};
constexpr std::string_view kCaccPloegParams[] = {"cacc_ploeg."};
constexpr std::string_view kMsAccParams[] = {"ms_acc."};
// The ACC fallback's gains and minGap are MS_ACC's.
constexpr std::string_view kMsCaccParams[] = {"ms_cacc.", "ms_acc."};

constexpr AlgorithmInfo kAlgorithmRows[] = {
    {Algorithm::kDB,
     "DB",
     "Direct braking, eq. (2): full braking from the lead's V2V brake event",
     {},
     &MakePerLaneController<&DbCommand>,
     &DbWeight,
     &NoBytes,
     ChunkSizeClass::kFast,
     true,
     &kDbBatch},
    {Algorithm::kSD, "SD",
     "Safe distance, eqs. (3)-(4): least deceleration that matches the "
     "predecessor's speed before the gap shrinks to T_thw*v + eps",
     kSdParams, &MakePerLaneController<&SdCommand>, &SdWeight, &NoBytes,
     ChunkSizeClass::kFast, true, &kSdBatch},
    {Algorithm::kSMC, "SMC",
     "Sliding-mode CACC (PATH), eqs. (5)-(7): predecessor and lead "
     "accelerations with spacing-error feedback",
     kSmcParams, &MakePerLaneController<&SmcCommand>, &SmcWeight, &NoBytes,
     ChunkSizeClass::kFast, true, &kSmcBatch},
    {Algorithm::kTKED, "TKED",
     "Cooperative MPC, eqs. (8)-(11): one planner minimises the summed "
     "relative kinetic energy density of every pair next to an ICV",
     kTkedParams, &MakeTkedController, &TkedWeight, &TkedBytes,
     ChunkSizeClass::kSlow, true},
    // The literature's controllers (docs/model.md section 5).
    {Algorithm::kACC, "ACC",
     "Constant-time-gap ACC (Plexe; Rajamani eq. 6.18): u = -(1/T)(v - v_p + "
     "lambda(-s + T v + s0)), under a cruise control at v0",
     kAccParams, &MakePerLaneController<&AccCommand>, &AccWeight, &NoBytes,
     ChunkSizeClass::kFast, false},
    {Algorithm::kCaccPath, "CACC_PATH",
     "PATH CACC with Plexe's gains (Rajamani eq. 7.39): SMC's kernel at "
     "C1 = 0.5, omega_n = 0.2, xi = 1 and a constant 5 m spacing",
     kCaccPathParams, &MakePerLaneController<&CaccPathCommand>, &CaccPathWeight,
     &NoBytes, ChunkSizeClass::kFast, false},
    {Algorithm::kCaccPloeg, "CACC_PLOEG",
     "Ploeg et al. (2011) CACC as in Plexe: h u' = -u + kp(s - r - h v) + "
     "kd(v_p - v - h a) + u_p, u_p by V2V",
     kCaccPloegParams,
     &MakeStatefulLaneController<PloegState, &CaccPloegCommand>,
     &CaccPloegWeight, &StateBytes<PloegState>, ChunkSizeClass::kFast, false},
    {Algorithm::kMsAcc, "MS_ACC",
     "Milanes-Shladover ACC as in SUMO's MSCFModel_ACC: speed, gap, "
     "gap-closing and collision-avoidance laws, safe-speed override",
     kMsAccParams, &MakeStatefulLaneController<MsAccState, &MsAccCommand>,
     &MsAccWeight, &StateBytes<MsAccState>, ChunkSizeClass::kFast, false},
    {Algorithm::kMsCacc, "MS_CACC",
     "Milanes-Shladover CACC as in SUMO's MSCFModel_CACC; falls back to "
     "MS_ACC's law behind a car that sends no V2V",
     kMsCaccParams, &MakeStatefulLaneController<MsCaccState, &MsCaccCommand>,
     &MsCaccWeight, &StateBytes<MsCaccState>, ChunkSizeClass::kFast, false},
};
static_assert(
    [] {
      if (std::size(kAlgorithmRows) != std::size(kAlgorithms)) return false;
      for (std::size_t i = 0; i < std::size(kAlgorithmRows); ++i) {
        if (kAlgorithmRows[i].algorithm != kAlgorithms[i]) return false;
      }
      return true;
    }(),
    "one catalogue row per Algorithm, in the order of their values");

// The longest reaction delay of a driver, in steps.
int64_t MaxReactionSteps(const Params& p) {
  return hv_paper::ReactionSteps(std::min(p.hv.reaction_time_s.max, 1e6),
                                 p.time.dt_s);
}

// The delayed reading's speed history (8 bytes per car and step of delay).
int64_t PaperDriverBytes(const Params& p) {
  if (p.hv.reaction != HvReaction::kDelayed) return 0;
  return 8 * int64_t{p.platoon.n_vehicles} * (MaxReactionSteps(p) + 1);
}

// hv_following.h: per car a ring of perceptions (3 doubles per step of
// delay), the delays, Gipps' drivers (6 doubles).
int64_t FollowingDriverBytes(const Params& p) {
  const int64_t n = p.platoon.n_vehicles;
  return n * (24 * (MaxReactionSteps(p) + 1) + 8 + 48);
}

// The driver models' cost beyond the paper's per vehicle-step, SD = 1 (the
// algorithms' units). Measured on one core with
//   build/platoonlab run --algorithms SD --mpr 0,0.5 --iterations 3000
//       --threads 1 --seed 42 --set hv.model=M --json out.json
// as wall time / vehicle-steps, twice in turn on a busy machine (load ~22):
// paper 55 and 41 ns, idm 78 and 83, gipps 86 and 86, ovm 138 and 96 (OVM's
// tanh); the extra over the paper's, in units of the paper's 41-55 ns SD
// vehicle-step, rounded up.
constexpr double kIdmExtraWeight = 1.0;
constexpr double kGippsExtraWeight = 1.1;
constexpr double kOvmExtraWeight = 1.7;

constexpr DriverModelInfo kDriverRows[] = {
    {HvModel::kPaper, "paper",
     "the paper's stimulus-response model, eq. (1): a_des = alpha_i (v_{i-1} "
     "- v_i) after the reaction time (hv.reaction, hv.brake_lights, "
     "hv.looming_threshold_radps)",
     &MakePaperDriver, &PaperDriverBytes, true, 0.0},
    {HvModel::kIdm, "idm",
     "the Intelligent Driver Model (Treiber, Hennecke & Helbing 2000) on what "
     "the driver saw RT_i ago (hv.idm.*)",
     &MakeFollowingDriver, &FollowingDriverBytes, false, kIdmExtraWeight},
    {HvModel::kGipps, "gipps",
     "Gipps' safe-speed model (1981) with its published per-driver "
     "distributions, on what the driver saw RT_i ago (hv.gipps.*)",
     &MakeFollowingDriver, &FollowingDriverBytes, false, kGippsExtraWeight},
    {HvModel::kOvm, "ovm",
     "the optimal velocity model (Bando et al. 1995) with its calibrated "
     "optimal-velocity function, on what the driver saw RT_i ago (hv.ovm.*)",
     &MakeFollowingDriver, &FollowingDriverBytes, false, kOvmExtraWeight},
};
static_assert(
    [] {
      const HvModel models[] = {HvModel::kPaper, HvModel::kIdm, HvModel::kGipps,
                                HvModel::kOvm};
      if (std::size(kDriverRows) != std::size(models)) return false;
      for (std::size_t i = 0; i < std::size(kDriverRows); ++i) {
        if (kDriverRows[i].model != models[i]) return false;
        if (static_cast<std::size_t>(kDriverRows[i].model) != i) return false;
      }
      return true;
    }(),
    "one driver row per HvModel, in the order of their values");

}  // namespace

const char* ChunkSizeClassName(ChunkSizeClass size_class) {
  return size_class == ChunkSizeClass::kSlow ? "slow" : "fast";
}

std::span<const AlgorithmInfo> AlgorithmCatalogue() { return kAlgorithmRows; }

const AlgorithmInfo& AlgorithmInfoOf(Algorithm algorithm) {
  const std::size_t i = static_cast<std::size_t>(algorithm);
  return kAlgorithmRows[i < std::size(kAlgorithmRows) ? i : 0];
}

std::vector<std::string> ParamKeysOf(const AlgorithmInfo& info) {
  std::vector<std::string> keys;
  for (const ParamInfo& p : ParamRegistry()) {
    for (std::string_view prefix : info.param_prefixes) {
      if (p.key.starts_with(prefix)) {
        keys.push_back(p.key);
        break;
      }
    }
  }
  return keys;
}

std::span<const DriverModelInfo> DriverModelCatalogue() { return kDriverRows; }

const DriverModelInfo& DriverModelInfoOf(HvModel model) {
  const std::size_t i = static_cast<std::size_t>(model);
  return kDriverRows[i < std::size(kDriverRows) ? i : 0];
}

std::unique_ptr<Controller> MakeController(Algorithm algorithm,
                                           const Params& params) {
  return AlgorithmInfoOf(algorithm).make_controller(params);
}

std::unique_ptr<Driver> MakeDriver(const Params& params) {
  return DriverModelInfoOf(params.hv.model).make_driver(params);
}

}  // namespace simcore
