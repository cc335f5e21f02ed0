// The batched step engine (docs/model.md section 12): Simulator::RunBatch,
// the instruction-set dispatch and PLATOONLAB_SIMD. The kernels are in
// batch_kernel.h, compiled once per path.
#include "batch_engine.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "hv_paper.h"
#include "simcore/catalogue.h"
#include "simcore/engine.h"
#include "simcore/models.h"
#include "simcore/record_schema.h"
#include "simcore/ssm.h"

namespace simcore {
namespace {

bool CpuHas(SimdPath path) {
  const CpuFeatures cpu = ThisCpuFeatures();
  switch (path) {
    case SimdPath::kSse2:
      return cpu.sse2;
    case SimdPath::kAvx2:
      return cpu.avx2;
    case SimdPath::kAvx512:
      return cpu.avx512;
  }
  return false;
}

std::atomic<int> g_path{-1};  // -1: not forced (DefaultSimdPath)

constexpr SimdPath kPaths[] = {SimdPath::kSse2, SimdPath::kAvx2,
                               SimdPath::kAvx512};

bool CancelRequested(const void* arg) {
  return static_cast<const std::atomic<bool>*>(arg)->load(
      std::memory_order_relaxed);
}

}  // namespace

CpuFeatures ThisCpuFeatures() {
  CpuFeatures cpu;
#if defined(__x86_64__) || defined(__i386__)
  cpu.sse2 = true;  // x86-64's baseline
  cpu.avx2 = __builtin_cpu_supports("avx2");
  cpu.avx512 = __builtin_cpu_supports("avx512f") &&
               __builtin_cpu_supports("avx512dq") &&
               __builtin_cpu_supports("avx512vl");
#endif
  return cpu;
}

std::optional<SimdPath> DefaultSimdPath(const CpuFeatures& cpu) {
  if (cpu.avx512) return SimdPath::kAvx512;
  if (cpu.avx2) return SimdPath::kAvx2;
  // GCC's SSE2 code for the kernels is slower than the scalar reference
  // (docs/model.md section 12): without AVX2, the scalar path is the default.
  return std::nullopt;
}

const char* SimdPathName(SimdPath path) {
  switch (path) {
    case SimdPath::kSse2:
      return "sse2";
    case SimdPath::kAvx2:
      return "avx2";
    case SimdPath::kAvx512:
      return "avx512";
  }
  return "sse2";
}

std::vector<SimdPath> SupportedSimdPaths() {
  std::vector<SimdPath> out;
  for (SimdPath p : kPaths) {
    if (CpuHas(p)) out.push_back(p);
  }
  return out;
}

std::string SupportedSimdPathNames() {
  std::string out;
  for (SimdPath p : SupportedSimdPaths()) {
    if (!out.empty()) out += ", ";
    out += SimdPathName(p);
  }
  return out;
}

Status SetSimdPath(SimdPath path) {
  if (!CpuHas(path)) {
    return Status::InvalidArgument(
        kSimdEnv, std::string("this CPU has no ") + SimdPathName(path) +
                      " path (it has: " + SupportedSimdPathNames() + ")");
  }
  g_path.store(static_cast<int>(path), std::memory_order_relaxed);
  return Status::Ok();
}

Status SelectSimdPathFromEnvironment() {
  const char* value = std::getenv(kSimdEnv);
  if (!value || !*value) {
    g_path.store(-1, std::memory_order_relaxed);  // the CPU's default
    return Status::Ok();
  }
  for (SimdPath p : kPaths) {
    if (std::string(value) == SimdPathName(p)) return SetSimdPath(p);
  }
  return Status::InvalidArgument(
      kSimdEnv, std::string("'") + value +
                    "' is not a path: sse2, avx2 or avx512 (this CPU has: " +
                    SupportedSimdPathNames() + ")");
}

std::optional<SimdPath> ActiveSimdPath() {
  const int p = g_path.load(std::memory_order_relaxed);
  if (p < 0) return DefaultSimdPath(ThisCpuFeatures());
  return static_cast<SimdPath>(p);
}

std::string ActiveEngineName() {
  const std::optional<SimdPath> path = ActiveSimdPath();
  if (!path) return "scalar (no AVX2)";
  return std::string("batched on the ") + SimdPathName(*path) + " path";
}

bool BatchedEngineRuns(const Params& params, Algorithm algorithm) {
  // What the kernels model exactly (batch_kernel.h); anything else runs the
  // scalar reference. The platoon's draws (icv.placement, fleet.*,
  // platoon.v0_distribution) are the lanes' data, so every value of them is
  // modelled; the step's rules are the paper's driver, the fixed lossless
  // V2V delay and the lead braking to a stop.
  return AlgorithmInfoOf(algorithm).batch_kernels != nullptr &&
         params.hv.model == HvModel::kPaper &&
         params.lead.manoeuvre == LeadManoeuvre::kStop &&
         params.v2v.latency == V2vLatency::kFixed &&
         params.v2v.loss == V2vLoss::kNone && params.platoon.v0_kmh.min > 0.0 &&
         BatchStateBytes(params) <= kMaxBatchStateBytes;
}

size_t BatchStateBytes(const Params& p) {
  // As Simulator::RunBatch sizes BatchState::soa below.
  constexpr size_t L = batch::kLanes;
  const size_t cl = static_cast<size_t>(p.platoon.n_vehicles) * L;
  const size_t ring = static_cast<size_t>(p.icv.comm_delay_steps + 1) * L;
  const hv_paper::Settings hv = hv_paper::SettingsOf(p);
  double rt_max = p.hv.reaction_time_s.max;
  if (p.fleet.truck_share > 0.0)
    rt_max = std::max(rt_max, p.fleet.truck.reaction_time_s.max);
  if (p.fleet.bus_share > 0.0)
    rt_max = std::max(rt_max, p.fleet.bus.reaction_time_s.max);
  const size_t hist =
      hv.delayed ? cl * static_cast<size_t>(
                            hv_paper::ReactionSteps(rt_max, p.time.dt_s) + 1)
                 : 0;
  return sizeof(double) * (cl * 14 + 2 * ring + hist);
}

namespace {

// The engine's side of a job: which iteration each lane runs, and where its
// record goes.
struct Feed {
  Simulator::BatchState* b = nullptr;
  const Params* p = nullptr;
  double mpr = 0.0;
  uint64_t study_seed = 0;
  uint64_t first = 0;
  uint64_t count = 0;
  uint64_t next = 0;  // the next iteration to load (0-based in the call)
  IterationRecord* out = nullptr;
};

}  // namespace

// Loads iteration `next` of the feed into lane l, or parks the lane (every car
// stopped, nothing recorded) when none is left.
static void LoadLane(batch::Job& job, Feed& f, int l) {
  constexpr int L = batch::kLanes;
  Simulator::BatchState& b = *f.b;
  const int n = job.n;
  const bool load = f.next < f.count;
  job.active[l] = load ? 1 : 0;
  job.steps[l] = 0;
  job.step[l] = 0.0;
  job.crash_count[l] = 0;
  job.contacts[l] = 0;
  job.energy_loss_j[l] = 0.0;
  job.min_ttc_s[l] = kNoTtc;
  job.tet_s[l] = 0.0;
  job.tit_s2[l] = 0.0;
  job.drac_max_mps2[l] = 0.0;
  job.mttc_min_s[l] = kNoMttc;
  if (!load) {
    for (int i = 0; i < n; ++i) {
      const size_t j = static_cast<size_t>(i) * L + l;
      job.v[j] = job.a[j] = job.a_des[j] = job.v_prev[j] = 0.0;
    }
    return;
  }
  const uint64_t slot = f.next++;
  b.lane_slot[l] = slot;
  Platoon& pl = b.platoons[l];
  pl = DrawPlatoon(*f.p, f.study_seed, f.first + slot);
  const std::vector<VehicleType> types = pl.Types(IcvCount(pl.n, f.mpr));
  std::copy(types.begin(), types.end(), job.types + static_cast<size_t>(l) * n);
  job.v0_mps[l] = pl.v0_mps;
  double min_gap = std::numeric_limits<double>::infinity();
  for (int i = 1; i < n; ++i) {
    min_gap = std::min(
        min_gap, BumperGap(pl.x0_m[i - 1], pl.x0_m[i], pl.length_m[i - 1]));
  }
  job.min_gap_m[l] = min_gap;
  for (int i = 0; i < n; ++i) {
    const size_t j = static_cast<size_t>(i) * L + l;
    job.mass_kg[j] = pl.mass_kg[i];
    job.length_m[j] = pl.length_m[i];
    job.max_decel_mps2[j] = pl.max_decel_mps2[i];
    job.gap0_m[j] = pl.gap_m[i];
    job.alpha_per_s[j] = pl.sensitivity_per_s[i];
    job.reaction_steps[j] = i == 0
                                ? 0.0
                                : static_cast<double>(hv_paper::ReactionSteps(
                                      pl.reaction_time_s[i], job.k.dt_s));
    job.is_icv[j] = types[i] == VehicleType::kICV ? 1.0 : 0.0;
    job.x[j] = pl.x0_m[i];
    job.v[j] = pl.v0_mps;
    job.a[j] = 0.0;
    job.a_des[j] = 0.0;
    job.v_prev[j] = pl.v0_mps;
    job.brake_step[j] = -1.0;
    job.cue_step[j] = -1.0;
    job.contacted[j] = 0;
    job.hit[j] = 0;
  }
}

// lane_done: the record of lane l's iteration, as RunPlatoon fills it, in its
// iteration's slot; then the next iteration into the lane.
static bool LaneDone(batch::Job* job, int l) {
  Feed& f = *static_cast<Feed*>(job->owner);
  Simulator::BatchState& b = *f.b;
  const Platoon& pl = b.platoons[l];
  const int n = job->n;
  IterationRecord* r = &f.out[b.lane_slot[l]];
  static_assert(FieldCount<decltype(IterationFields())>() == 15,
                "a new record field: set its value in the batched engine too");
  ResetIterationFields(r);
  r->iteration = f.first + b.lane_slot[l];
  r->stream_seed = pl.stream_seed;
  r->layout = LayoutString(
      std::vector<VehicleType>(job->types + static_cast<size_t>(l) * n,
                               job->types + static_cast<size_t>(l + 1) * n));
  const CrashRecord* c0 = job->crashes + static_cast<ptrdiff_t>(l) * (n - 1);
  r->crash_records.assign(c0, c0 + job->crash_count[l]);
  // The crash's safety measures (ssm.h), from the same inputs as Collide's.
  for (CrashRecord& c : r->crash_records) {
    const int i = c.car - 1;
    const CrashDeltaV dv =
        ImpactDeltaV(pl.mass_kg[i - 1], pl.mass_kg[i], c.impact_speed_mps,
                     f.p->crash.restitution);
    c.delta_v_front_mps = dv.front_mps;
    c.delta_v_rear_mps = dv.rear_mps;
    c.injury_risk = InjuryRisk(f.p->ssm, std::max(dv.front_mps, dv.rear_mps));
  }
  r->crashes = job->crash_count[l];
  r->contacts = job->contacts[l];
  r->energy_loss_j = job->energy_loss_j[l];
  r->steps = job->steps[l];
  r->min_gap_m = job->min_gap_m[l];
  r->min_ttc_s = job->min_ttc_s[l];
  r->tet_s = job->tet_s[l];
  r->tit_s2 = job->tit_s2[l];
  r->drac_max_mps2 = job->drac_max_mps2[l];
  r->mttc_min_s = job->mttc_min_s[l];
  LoadLane(*job, f, l);
  return true;
}

void Simulator::RunBatch(Algorithm algorithm, double mpr, uint64_t study_seed,
                         uint64_t first, uint64_t count, IterationRecord* out) {
  cancelled_ = false;
  const std::optional<SimdPath> path = ActiveSimdPath();
  if (!path || !BatchedEngineRuns(params_, algorithm)) {
    for (uint64_t i = 0; i < count && !cancelled_; ++i) {
      Run(algorithm, mpr, study_seed, first + i, &out[i]);
    }
    return;
  }
  if (count == 0) return;
  const batch::Kernel kernel =
      AlgorithmInfoOf(algorithm).batch_kernels->path[static_cast<int>(*path)];
  constexpr int L = batch::kLanes;
  const int n = params_.platoon.n_vehicles;
  if (!batch_) batch_ = std::make_unique<BatchState>();
  BatchState& b = *batch_;
  batch::Job& job = b.job;
  job = batch::Job{};
  batch::Constants& k = job.k;
  const Params& p = params_;
  k.dt_s = p.time.dt_s;
  k.tau_s = p.kinematics.tau_s;
  k.c_old = (k.tau_s - k.dt_s) / k.tau_s;
  k.c_des = k.dt_s / k.tau_s;
  k.a_max_mps2 = p.kinematics.a_max_mps2;
  k.v_stop_mps = p.time.v_stop_mps;
  k.contact_gap_m = p.crash.contact_gap_m;
  k.restitution = p.crash.restitution;
  k.max_steps = static_cast<int>(std::lround(p.time.t_max_s / p.time.dt_s));
  k.comm_delay_steps = p.icv.comm_delay_steps;
  k.ring = k.comm_delay_steps + 1;
  const hv_paper::Settings hv = hv_paper::SettingsOf(p);
  k.hv_delayed = hv.delayed;
  k.commanded_lights = hv.commanded_lights;
  k.brake_light_mps2 = hv.brake_light_mps2;
  k.looming_radps = hv.looming_radps;
  // The longest reaction any iteration can draw (each class's clamp).
  double rt_max = p.hv.reaction_time_s.max;
  if (p.fleet.truck_share > 0.0)
    rt_max = std::max(rt_max, p.fleet.truck.reaction_time_s.max);
  if (p.fleet.bus_share > 0.0)
    rt_max = std::max(rt_max, p.fleet.bus.reaction_time_s.max);
  k.hist_len = hv.delayed ? hv_paper::ReactionSteps(rt_max, k.dt_s) + 1 : 1;
  k.sd_time_headway_s = p.sd.time_headway_s;
  k.sd_eps_m = p.sd.eps_m;
  k.smc_c = p.smc.c;
  k.smc_omega_n_radps = p.smc.omega_n_radps;
  k.smc_xi = p.smc.xi;
  k.smc_q = p.smc.xi + std::sqrt(p.smc.xi * p.smc.xi - 1.0);
  k.ttc_threshold_s = p.ssm.ttc_threshold_s;
  job.n = n;

  // The arrays, [car][lane] (the delayed speeds [car][slot][lane]).
  const size_t cl = static_cast<size_t>(n) * L;
  const size_t ring = static_cast<size_t>(k.ring) * L;
  const size_t hist = k.hv_delayed ? cl * k.hist_len : 0;
  b.soa.assign(cl * 14 + 2 * ring + hist, 0.0);
  double* q = b.soa.data();
  auto take = [&q](size_t size) {
    double* r = q;
    q += size;
    return r;
  };
  job.mass_kg = take(cl);
  job.length_m = take(cl);
  job.max_decel_mps2 = take(cl);
  job.gap0_m = take(cl);
  job.alpha_per_s = take(cl);
  job.reaction_steps = take(cl);
  job.is_icv = take(cl);
  job.x = take(cl);
  job.v = take(cl);
  job.a = take(cl);
  job.a_des = take(cl);
  job.v_prev = take(cl);
  job.brake_step = take(cl);
  job.cue_step = take(cl);
  job.lead_v_ring = take(ring);
  job.lead_a_ring = take(ring);
  job.v_hist = take(hist);
  b.flags.assign(2 * cl, 0);
  job.contacted = b.flags.data();
  job.hit = b.flags.data() + cl;
  b.types.assign(cl, VehicleType::kLeader);
  job.types = b.types.data();
  b.crashes.assign(static_cast<size_t>(L) * std::max(1, n - 1), CrashRecord{});
  job.crashes = b.crashes.data();
  job.cancel_requested = cancel_ ? &CancelRequested : nullptr;
  job.cancel_arg = cancel_;
  job.lane_done = &LaneDone;

  Feed feed;
  feed.b = &b;
  feed.p = &p;
  feed.mpr = mpr;
  feed.study_seed = study_seed;
  feed.first = first;
  feed.count = count;
  feed.out = out;
  job.owner = &feed;
  // Lanes take iterations in order: lane l the l-th, then each lane that ends
  // the next one left.
  for (int l = 0; l < L; ++l) LoadLane(job, feed, l);

  kernel(&job);
  if (job.cancelled) cancelled_ = true;
}

}  // namespace simcore
