// The batched step engine's job (internal to simcore; docs/model.md section
// 12): the iterations of one (algorithm, MPR) point, kLanes of them at a time
// in lockstep, their state a structure of arrays indexed
// [car * kLanes + lane]. When a lane's iteration ends, the engine's lane_done
// hands out its record and loads the point's next iteration into the lane
// (refill), so that no lane waits for the longest iteration of a batch.
// Plain data only: the kernels (batch_kernel.h) are compiled once per
// instruction set (batch_sse2.cc, batch_avx2.cc, batch_avx512.cc) and must
// share no inline function or template with the rest of the program (the
// linker could pick one ISA's copy for all), so this header includes nothing
// but <cstdint> and types.h's plain structs.
#ifndef SIMCORE_SRC_BATCH_JOB_H_
#define SIMCORE_SRC_BATCH_JOB_H_

#include <cstdint>

#include "simcore/types.h"

namespace simcore::batch {

// Lanes: 16 doubles are 2 AVX-512, 4 AVX2 or 8 SSE2 vectors.
inline constexpr int kLanes = 16;

// The model's figures the kernel reads (from Params, once per job).
struct Constants {
  double dt_s, tau_s, a_max_mps2, v_stop_mps;
  double c_old, c_des;  // eq. (13): (tau - dt) / tau and dt / tau
  double contact_gap_m, restitution;
  int max_steps;
  int comm_delay_steps;
  int ring;  // comm_delay_steps + 1
  // The paper's HV model.
  bool hv_delayed;          // hv.reaction = delayed
  bool commanded_lights;    // hv.brake_lights = commanded
  double brake_light_mps2;  // lights on when a < this (actual lights)
  double looming_radps;     // 0: off
  int hist_len;  // delayed reading: the speed ring's length (max steps + 1)
  // The ICV rules.
  double sd_time_headway_s, sd_eps_m;
  double smc_c, smc_omega_n_radps, smc_xi, smc_q;  // q = xi + sqrt(xi^2 - 1)
  // The surrogate safety measures (simcore/ssm.h).
  double ttc_threshold_s;
};

// The buffers of a job (sized by the engine; the kernel allocates nothing).
// Per car and lane unless noted.
struct Job {
  Constants k;
  int n = 0;  // cars (every lane the same)
  // The platoon of each lane's iteration (written by lane_done).
  double *mass_kg, *length_m, *max_decel_mps2;
  double* gap0_m;          // initial bumper gap (SMC's s_des)
  double* alpha_per_s;     // HV sensitivity
  double* reaction_steps;  // ceil(RT / dt), as a double
  double* is_icv;          // 1.0 / 0.0 (cars 2..n)
  // The state.
  double *x, *v, *a, *a_des, *v_prev;
  double *brake_step, *cue_step;      // -1 while not (onset reading)
  double* v_hist;                     // delayed: [car][hist_len][lane]
  double *lead_v_ring, *lead_a_ring;  // [ring][lane], by the job's step
  unsigned char *contacted, *hit;
  VehicleType* types;  // [lane][car]
  // Per lane.
  double v0_mps[kLanes];
  double step[kLanes];  // the lane's own step k, as a double
  int steps[kLanes];    // steps done
  unsigned char active[kLanes];
  int crash_count[kLanes];
  int contacts[kLanes];
  double energy_loss_j[kLanes];
  double min_gap_m[kLanes], min_ttc_s[kLanes];
  double tet_s[kLanes], tit_s2[kLanes], drac_max_mps2[kLanes];
  double mttc_min_s[kLanes];
  CrashRecord* crashes;  // lane l's at crashes[l * (n - 1) ...]
  // Called for every lane whose iteration ended at this step: hands out its
  // record and loads the next iteration into it (or clears active[lane]).
  // Returns false to stop the job (cancelled).
  bool (*lane_done)(Job* job, int lane) = nullptr;
  void* owner = nullptr;
  // Cancellation: polled once per step; then the kernel returns.
  bool (*cancel_requested)(const void* arg) = nullptr;
  const void* cancel_arg = nullptr;
  bool cancelled = false;
};

using Kernel = void (*)(Job* job);

// One kernel per instruction-set path (SimdPath order: sse2, avx2, avx512).
struct Kernels {
  Kernel path[3];
};

// The kernels of the per-car rules (batch_*.cc).
#define SIMCORE_BATCH_DECLARE(SUFFIX) \
  void DbKernel##SUFFIX(Job* job);    \
  void SdKernel##SUFFIX(Job* job);    \
  void SmcKernel##SUFFIX(Job* job);
SIMCORE_BATCH_DECLARE(Sse2)
SIMCORE_BATCH_DECLARE(Avx2)
SIMCORE_BATCH_DECLARE(Avx512)
#undef SIMCORE_BATCH_DECLARE

}  // namespace simcore::batch

#endif  // SIMCORE_SRC_BATCH_JOB_H_
