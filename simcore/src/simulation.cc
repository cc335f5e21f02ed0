#include "simcore/simulation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "batch_engine.h"
#include "controller.h"
#include "driver.h"
#include "hv_driver.h"
#include "simcore/models.h"
#include "simcore/record_schema.h"
#include "simcore/ssm.h"
#include "v2v_channel.h"

namespace simcore {

namespace {

// One iteration's state, sized once per platoon size so that steps never
// allocate, and the stages of a step: Sense -> Decide -> Integrate -> Collide
// -> Measure (docs/model.md section 3). Arrays index 0 = car 1. Internal to
// this file, so that the compiler inlines each stage into the step loop.
struct Pipeline {
  explicit Pipeline(const Params& params)
      : prm(params),
        hv(MakeDriver(params)),
        paper(dynamic_cast<PaperDriver*>(hv.get())) {}

  // Before step 0: every car at v0 and a = 0 at its initial position.
  void Begin(const Platoon& platoon, int icv_count);
  // The start of step k: what the HVs see and the V2V messages.
  void Sense(int k);
  // a_des of every car: the lead, the HVs, the ICVs' controller, then the
  // clamp to [-D_i, a_max].
  void Decide(Controller* controller);
  // Eq. (13) for every car.
  void Integrate();
  // Eqs. (14)-(16), front to back; contacts and crashes into `out`.
  void Collide(double t_after, IterationRecord* out);
  // The safety margins of the state after the step (min gap, min TTC), the
  // trace sample; true when every car has stopped.
  bool Measure(double t_after, std::vector<TraceSample>* trace);

  void AppendTrace(double t, std::vector<TraceSample>* trace) const;
  // The lead's desired acceleration at step k (lead.manoeuvre, docs/model.md
  // section 11.4), before the clamp to [-D_1, a_max].
  double LeadCommand(int k);

  const Params& prm;
  std::unique_ptr<Driver> hv;  // the catalogue's model for hv.model
  // hv itself when it is the paper's model: called as the final class, so
  // that its Sense and Decide inline into the step loop.
  PaperDriver* paper = nullptr;
  const Platoon* p = nullptr;
  int n = 0;
  std::vector<double> x_m, v_mps, a_mps2, a_des_mps2;
  std::vector<double> v_prev_mps;  // speeds at the start of the previous step
  std::vector<VehicleType> types;
  std::vector<int> hvs;               // 0-based indices of the HVs, ascending
  std::vector<int> icvs;              // 0-based indices of the ICVs, ascending
  std::vector<char> pair_contacted;   // pair (i-1, i) has had its first contact
  std::vector<char> hit_by_follower;  // car i has been hit by car i+1
  std::vector<char> contact_now;      // for the trace
  V2vChannel v2v;        // every car's messages, icv.comm_delay_steps late
  StepView view;         // what the ICVs see, updated by Sense
  double min_gap = 0.0;  // [m] over all pairs and steps so far
  double min_ttc = kNoTtc;
  SsmAccumulator ssm;  // the surrogate safety measures so far (simcore/ssm.h)
  double lead_cmd = 0.0;     // the lead's command of this step
  int lead_brake_step = -1;  // the first step the lead commanded braking
  bool slowed = false;       // slow_to: the lead has reached its speed
};

double Pipeline::LeadCommand(int k) {
  const double v = v_mps[0];
  const double dmax = p->max_decel_mps2[0];
  const LeadParams& lead = prm.lead;
  const double t = k * prm.time.dt_s;
  double a = 0.0;
  switch (lead.manoeuvre) {
    case LeadManoeuvre::kStop:
      return v > 0.0 ? -dmax : 0.0;
    case LeadManoeuvre::kSlowTo:
      // Released when the actuator's lag would carry it to the speed:
      // a first-order lag sheds a further a * tau after the release.
      slowed = slowed ||
               v + a_mps2[0] * prm.kinematics.tau_s <= lead.slow_to_kmh / 3.6;
      return slowed ? 0.0 : -dmax;
    case LeadManoeuvre::kPulse:
      a = t < lead.pulse_s ? -lead.pulse_decel_mps2 : 0.0;
      break;
    case LeadManoeuvre::kStopAndGo:
      a = -lead.wave_amplitude_mps2 *
          std::sin(2.0 * std::numbers::pi * t / lead.wave_period_s);
      break;
    case LeadManoeuvre::kProfile: {
      const std::vector<double>& ts = lead.profile_t_s;
      const std::vector<double>& as = lead.profile_a_mps2;
      if (t <= ts.front()) {
        a = as.front();
      } else if (t >= ts.back()) {
        a = as.back();
      } else {
        const size_t j = static_cast<size_t>(
            std::upper_bound(ts.begin(), ts.end(), t) - ts.begin());
        const double w = (t - ts[j - 1]) / (ts[j] - ts[j - 1]);
        a = as[j - 1] + w * (as[j] - as[j - 1]);
      }
      break;
    }
  }
  // A stopped lead does not brake further (nor roll back).
  return v > 0.0 || a > 0.0 ? a : 0.0;
}

void Pipeline::Begin(const Platoon& platoon, int icv_count) {
  p = &platoon;
  n = platoon.n;
  const int comm_delay = prm.icv.comm_delay_steps;
  for (auto* vec : {&x_m, &v_mps, &a_mps2, &a_des_mps2}) vec->assign(n, 0.0);
  v_prev_mps.assign(n, platoon.v0_mps);
  types = platoon.Types(icv_count);
  hvs.clear();
  hvs.reserve(n);
  icvs.clear();
  icvs.reserve(n);
  pair_contacted.assign(n, 0);
  hit_by_follower.assign(n, 0);
  contact_now.assign(n, 0);
  v2v.Begin(n, comm_delay, platoon.v0_mps, prm.v2v, platoon.stream_seed);
  lead_cmd = 0.0;
  lead_brake_step = -1;
  slowed = false;
  for (int i = 0; i < n; ++i) {
    x_m[i] = platoon.x0_m[i];
    v_mps[i] = platoon.v0_mps;
    if (types[i] == VehicleType::kHV) hvs.push_back(i);
    if (types[i] == VehicleType::kICV) icvs.push_back(i);
  }
  hv->BeginIteration(platoon);

  view = StepView{};
  view.n = n;
  view.x_m = x_m.data();
  view.v_mps = v_mps.data();
  view.a_mps2 = a_mps2.data();
  view.v_prev_mps = v_prev_mps.data();
  view.brake_step = hv->brake_steps();
  view.cue_step = hv->cue_steps();
  view.msg = v2v.received();
  view.msg_fresh = v2v.fresh();
  view.type = types.data();
  view.platoon = &platoon;
  view.lead_v_msg_mps = platoon.v0_mps;

  min_gap = std::numeric_limits<double>::infinity();
  for (int i = 1; i < n; ++i) {
    min_gap = std::min(min_gap,
                       BumperGap(x_m[i - 1], x_m[i], platoon.length_m[i - 1]));
  }
  min_ttc = kNoTtc;
  ssm = SsmAccumulator{};
}

// The stages below work on raw views of the buffers (the hot path).

void Pipeline::Sense(int k) {
  const double* const v = v_mps.data();
  const double* const a = a_mps2.data();
  // a_des still holds the previous step's commands (0 before step 0).
  if (paper) {
    paper->Sense(k, x_m.data(), v, a, a_des_mps2.data());
  } else {
    hv->Sense(k, x_m.data(), v, a, a_des_mps2.data());
  }
  // The lead's command of this step (a function of time and its own state,
  // so known before it sends) and its brake event: the first step it brakes.
  lead_cmd = LeadCommand(k);
  if (lead_brake_step < 0 && lead_cmd < 0.0) lead_brake_step = k;
  // V2V: every car's state of step k - comm_delay (the initial state before),
  // or the newest message received under v2v.latency / v2v.loss; a_des is
  // the command each car executes (decided at step k - 1).
  v2v.Send(k, v, a, a_des_mps2.data());
  view.msg = v2v.received();
  const V2vMessage& lead = view.msg[0];
  view.lead_v_msg_mps = lead.v_mps;
  view.lead_a_msg_mps2 = lead.a_mps2;
  // The paper's lead brakes from k = 0: every message carries the event.
  view.lead_brake_received =
      lead_brake_step >= 0 && lead.sent_step >= lead_brake_step;
  view.step = k;
}

void Pipeline::Decide(Controller* controller) {
  double* const a_des = a_des_mps2.data();
  const double* const dmax = p->max_decel_mps2.data();
  const double a_max = prm.kinematics.a_max_mps2;
  a_des[0] = lead_cmd;  // the lead (Sense)
  if (paper) {
    paper->Decide(view.step, hvs, a_des);
  } else {
    hv->Decide(view.step, hvs, a_des);
  }
  if (controller) controller->Decide(view, icvs, a_des);
  for (int i = 0; i < n; ++i) {
    a_des[i] = std::clamp(a_des[i], -dmax[i], a_max);
    assert(std::isfinite(a_des[i]));
  }
}

void Pipeline::Integrate() {
  double* const x = x_m.data();
  double* const v = v_mps.data();
  double* const a = a_mps2.data();
  const double* const a_des = a_des_mps2.data();
  const double dt = prm.time.dt_s;
  const double tau = prm.kinematics.tau_s;
  std::copy_n(v, n, v_prev_mps.data());
  for (int i = 0; i < n; ++i) {
    CarState s{x[i], v[i], a[i]};
    simcore::Integrate(dt, tau, a_des[i], &s);
    x[i] = s.x_m;
    v[i] = s.v_mps;
    a[i] = s.a_mps2;
  }
}

void Pipeline::Collide(double t_after, IterationRecord* out) {
  double* const x = x_m.data();
  double* const v = v_mps.data();
  const VehicleType* const type = types.data();
  char* const contacted = pair_contacted.data();
  char* const hit = hit_by_follower.data();
  char* const now = contact_now.data();
  const double* const L = p->length_m.data();
  const double* const mass = p->mass_kg.data();
  const double contact_gap = prm.crash.contact_gap_m;
  const double restitution = prm.crash.restitution;
  for (int i = 1; i < n; ++i) {
    const double gap = BumperGap(x[i - 1], x[i], L[i - 1]);
    if (!(gap < contact_gap && v[i] > v[i - 1])) continue;
    now[i] = 1;
    const double impact = v[i] - v[i - 1];
    const CollisionOutcome c =
        simcore::Collide(mass[i - 1], v[i - 1], mass[i], v[i], restitution);
    v[i - 1] = std::max(0.0, c.v_pred_mps);
    v[i] = std::max(0.0, c.v_follower_mps);
    x[i] = x[i - 1] - L[i - 1] - contact_gap;  // the gap is now contact_gap
    ++out->contacts;
    const bool first = !contacted[i];
    contacted[i] = 1;
    if (first && !hit[i]) {
      const CrashDeltaV dv =
          ImpactDeltaV(mass[i - 1], mass[i], impact, restitution);
      out->crash_records.push_back(
          {i + 1, t_after, impact, c.energy_loss_j, type[i], type[i - 1],
           dv.front_mps, dv.rear_mps,
           InjuryRisk(prm.ssm, std::max(dv.front_mps, dv.rear_mps))});
      ++out->crashes;
      out->energy_loss_j += c.energy_loss_j;
    }
    hit[i - 1] = 1;
  }
}

bool Pipeline::Measure(double t_after, std::vector<TraceSample>* trace) {
  // TTC divides only when it can be a new minimum:
  // gap / closing < min  <=>  gap < min * closing.
  const double* const x = x_m.data();
  const double* const v = v_mps.data();
  const double* const a = a_mps2.data();
  const double* const L = p->length_m.data();
  const double v_stop = prm.time.v_stop_mps;
  const double dt = prm.time.dt_s;
  double gap_min = min_gap, ttc_min = min_ttc;
  SsmAccumulator acc = ssm;
  bool all_stopped = v[0] < v_stop;
  for (int i = 1; i < n; ++i) {
    const double gap = BumperGap(x[i - 1], x[i], L[i - 1]);
    gap_min = std::min(gap_min, gap);
    const double closing = v[i] - v[i - 1];
    const double g = std::max(gap, 0.0);
    if (closing > 0.0 && g < ttc_min * closing)
      ttc_min = std::min(ttc_min, g / closing);
    SsmAddLane(prm.ssm, dt, {gap, v[i], v[i - 1], a[i], a[i - 1]}, &acc);
    all_stopped = all_stopped && v[i] < v_stop;
  }
  min_gap = gap_min;
  min_ttc = ttc_min;
  ssm = acc;
  if (trace) {
    AppendTrace(t_after, trace);
    std::fill(contact_now.begin(), contact_now.end(), 0);  // Collide sets it
  }
  return all_stopped;
}

void Pipeline::AppendTrace(double t, std::vector<TraceSample>* trace) const {
  for (int i = 0; i < n; ++i) {
    const double gap = i == 0
                           ? std::numeric_limits<double>::quiet_NaN()
                           : BumperGap(x_m[i - 1], x_m[i], p->length_m[i - 1]);
    trace->push_back({t, i + 1, types[i], x_m[i], v_mps[i], a_mps2[i],
                      a_des_mps2[i], gap, contact_now[i] != 0});
  }
}

}  // namespace

// The pipeline of a simulator (the header can name only this type).
struct Simulator::StepPipeline : Pipeline {
  using Pipeline::Pipeline;
};

Simulator::Simulator(const Params& params)
    : params_(params), pipeline_(std::make_unique<StepPipeline>(params_)) {}

Simulator::~Simulator() = default;

Controller* Simulator::ControllerFor(Algorithm algorithm) {
  auto& slot = controllers_[static_cast<size_t>(algorithm)];
  if (!slot) slot = MakeController(algorithm, params_);
  return slot.get();
}

void Simulator::Run(Algorithm algorithm, double mpr, uint64_t study_seed,
                    uint64_t iteration, IterationRecord* out,
                    std::vector<TraceSample>* trace) {
  platoon_ = DrawPlatoon(params_, study_seed, iteration);
  RunPlatoon(algorithm, platoon_, IcvCount(platoon_.n, mpr), iteration, out,
             trace);
}

void Simulator::RunPlatoon(Algorithm algorithm, const Platoon& p, int icv_count,
                           uint64_t iteration, IterationRecord* out,
                           std::vector<TraceSample>* trace) {
  StepPipeline& step = *pipeline_;
  step.Begin(p, icv_count);
  cancelled_ = false;

  // Every field of the record schema starts at its reset value
  // (simcore/record_schema.h); the platoon's are set here, the step's measures
  // as they happen and at the end (the copy-out below).
  ResetIterationFields(out);
  out->iteration = iteration;
  out->stream_seed = p.stream_seed;
  out->layout = LayoutString(step.types);
  out->crash_records.clear();
  out->crash_records.reserve(p.n);

  Controller* controller =
      step.icvs.empty() ? nullptr : ControllerFor(algorithm);
  if (controller) controller->BeginIteration(step.view, step.icvs);
  if (trace) step.AppendTrace(0.0, trace);

  const double dt = params_.time.dt_s;
  const int max_steps =
      static_cast<int>(std::lround(params_.time.t_max_s / dt));
  for (int k = 0; k < max_steps; ++k) {
    // A TKED step solves an optimisation per ICV, so an iteration can take
    // seconds: the stop is polled per step, not per iteration.
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) {
      cancelled_ = true;
      break;
    }
    const double t_after = (k + 1) * dt;
    step.Sense(k);
    step.Decide(controller);
    step.Integrate();
    step.Collide(t_after, out);
    const bool all_stopped = step.Measure(t_after, trace);
    out->steps = k + 1;
    if (all_stopped) break;
  }

  // The copy-out of the measures kept by the step. A field added to the
  // schema is reset above; set it here (or where it is measured).
  static_assert(FieldCount<decltype(IterationFields())>() == 15,
                "a new record field: set its value in RunPlatoon");
  out->min_gap_m = step.min_gap;
  out->min_ttc_s = step.min_ttc;
  out->tet_s = step.ssm.tet_s;
  out->tit_s2 = step.ssm.tit_s2;
  out->drac_max_mps2 = step.ssm.drac_max_mps2;
  out->mttc_min_s = step.ssm.mttc_min_s;
  if (controller) {
    const SolverCounters c = controller->counters();
    out->solver_solves = c.solves;
    out->solver_fallbacks = c.fallbacks;
    out->solver_evaluations = c.evaluations;
  }
}

IterationRecord RunIteration(const Params& params, Algorithm algorithm,
                             double mpr, uint64_t study_seed,
                             uint64_t iteration) {
  Simulator sim(params);
  IterationRecord rec;
  sim.Run(algorithm, mpr, study_seed, iteration, &rec);
  return rec;
}

}  // namespace simcore
