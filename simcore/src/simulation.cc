#include "simcore/simulation.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "controller.h"
#include "hv_driver.h"
#include "simcore/models.h"

namespace simcore {

// Per-iteration state, sized once per platoon size so that steps never allocate.
struct Simulator::Buffers {
  explicit Buffers(const Params& params) : hv(params) {}

  HvDriver hv;
  int n = 0;
  std::vector<double> x, v, a, a_des;
  std::vector<VehicleType> type;
  std::vector<int> hvs;            // 0-based indices of the HVs, ascending
  std::vector<int> icvs;           // 0-based indices of the ICVs, ascending
  std::vector<char> pair_contacted;   // pair (i-1, i) has had its first contact
  std::vector<char> hit_by_follower;  // car i has been hit by car i+1
  std::vector<char> contact_now;      // for the trace
  std::vector<double> lead_v_hist, lead_a_hist;  // ring buffer, comm_delay + 1

  void Resize(int cars, int comm_delay) {
    n = cars;
    for (auto* vec : {&x, &v, &a, &a_des}) vec->assign(n, 0.0);
    type.assign(n, VehicleType::kHV);
    hvs.clear();
    hvs.reserve(n);
    icvs.clear();
    icvs.reserve(n);
    pair_contacted.assign(n, 0);
    hit_by_follower.assign(n, 0);
    contact_now.assign(n, 0);
    lead_v_hist.assign(comm_delay + 1, 0.0);
    lead_a_hist.assign(comm_delay + 1, 0.0);
  }
};

Simulator::Simulator(const Params& params)
    : params_(params), buf_(std::make_unique<Buffers>(params_)) {}

Simulator::~Simulator() = default;

Controller* Simulator::ControllerFor(Algorithm algorithm) {
  auto& slot = controllers_[static_cast<int>(algorithm)];
  if (!slot) slot = MakeController(algorithm, params_);
  return slot.get();
}

void Simulator::Run(Algorithm algorithm, double mpr, uint64_t study_seed,
                    uint64_t iteration, IterationRecord* out,
                    std::vector<TraceSample>* trace) {
  platoon_ = DrawPlatoon(params_, study_seed, iteration);
  RunPlatoon(algorithm, platoon_, IcvCount(platoon_.n, mpr), iteration, out, trace);
}

namespace {

void AppendTrace(std::vector<TraceSample>* trace, double t, const Platoon& p,
                 const std::vector<VehicleType>& type, const std::vector<double>& x,
                 const std::vector<double>& v, const std::vector<double>& a,
                 const std::vector<double>& a_des, const std::vector<char>& contact) {
  for (int i = 0; i < p.n; ++i) {
    const double gap = i == 0 ? std::numeric_limits<double>::quiet_NaN()
                              : BumperGap(x[i - 1], x[i], p.length_m[i - 1]);
    trace->push_back(
        {t, i + 1, type[i], x[i], v[i], a[i], a_des[i], gap, contact[i] != 0});
  }
}

}  // namespace

void Simulator::RunPlatoon(Algorithm algorithm, const Platoon& p, int icv_count,
                           uint64_t iteration, IterationRecord* out,
                           std::vector<TraceSample>* trace) {
  const Params& prm = params_;
  const int n = p.n;
  const double dt = prm.time.dt_s;
  const double tau = prm.kinematics.tau_s;
  const double a_max = prm.kinematics.a_max_mps2;
  const int comm_delay = prm.icv.comm_delay_steps;
  const double contact_gap = prm.crash.contact_gap_m;
  const int max_steps = static_cast<int>(std::lround(prm.time.t_max_s / dt));

  Buffers& b = *buf_;
  b.Resize(n, comm_delay);
  b.type = p.Types(icv_count);
  for (int i = 0; i < n; ++i) {
    b.x[i] = p.x0_m[i];
    b.v[i] = p.v0_mps;
    if (b.type[i] == VehicleType::kHV) b.hvs.push_back(i);
    if (b.type[i] == VehicleType::kICV) b.icvs.push_back(i);
  }
  b.hv.BeginIteration(p);
  std::fill(b.lead_v_hist.begin(), b.lead_v_hist.end(), p.v0_mps);

  out->iteration = iteration;
  out->stream_seed = p.stream_seed;
  out->layout = LayoutString(b.type);
  out->crashes = 0;
  out->energy_loss_j = 0.0;
  out->min_gap_m = std::numeric_limits<double>::infinity();
  out->min_ttc_s = kNoTtc;
  out->steps = 0;
  out->contacts = 0;
  out->solver_solves = 0;
  out->solver_fallbacks = 0;
  out->solver_evaluations = 0;
  out->crash_records.clear();
  out->crash_records.reserve(n);

  double min_gap = out->min_gap_m, min_ttc = kNoTtc;
  for (int i = 1; i < n; ++i) {
    min_gap = std::min(min_gap, BumperGap(b.x[i - 1], b.x[i], p.length_m[i - 1]));
  }

  Controller* controller = b.icvs.empty() ? nullptr : ControllerFor(algorithm);
  StepView view;
  view.n = n;
  view.x_m = b.x.data();
  view.v_mps = b.v.data();
  view.a_mps2 = b.a.data();
  view.type = b.type.data();
  view.platoon = &p;
  view.lead_v_msg_mps = p.v0_mps;
  if (controller) controller->BeginIteration(view, b.icvs);
  if (trace) AppendTrace(trace, 0.0, p, b.type, b.x, b.v, b.a, b.a_des, b.contact_now);

  // Raw views of the buffers: the step loop below is the hot path.
  double* const x = b.x.data();
  double* const v = b.v.data();
  double* const a = b.a.data();
  double* const a_des = b.a_des.data();
  VehicleType* const type = b.type.data();
  char* const pair_contacted = b.pair_contacted.data();
  char* const hit_by_follower = b.hit_by_follower.data();
  char* const contact_now = b.contact_now.data();
  double* const lead_v_hist = b.lead_v_hist.data();
  double* const lead_a_hist = b.lead_a_hist.data();
  const double* const L = p.length_m.data();
  const double* const mass = p.mass_kg.data();
  const double* const dmax = p.max_decel_mps2.data();
  const double v_stop = prm.time.v_stop_mps;
  const int ring = comm_delay + 1;
  for (int k = 0; k < max_steps; ++k) {
    // Sense: what the HVs see at the start of step k; the lead's V2V message.
    b.hv.Sense(k, v, a);
    lead_v_hist[k % ring] = v[0];
    lead_a_hist[k % ring] = a[0];
    if (k >= comm_delay) {
      view.lead_v_msg_mps = lead_v_hist[(k - comm_delay) % ring];
      view.lead_a_msg_mps2 = lead_a_hist[(k - comm_delay) % ring];
    }
    view.lead_brake_received = k >= comm_delay;  // the lead brakes from k = 0
    view.step = k;

    // Decide.
    a_des[0] = v[0] > 0.0 ? -dmax[0] : 0.0;  // the lead
    b.hv.Decide(k, b.hvs, a_des);
    if (controller) controller->Decide(view, b.icvs, b.a_des.data());
    for (int i = 0; i < n; ++i) {
      a_des[i] = std::clamp(a_des[i], -dmax[i], a_max);
      assert(std::isfinite(a_des[i]));
    }

    // Integrate, eq. (13).
    for (int i = 0; i < n; ++i) {
      CarState s{x[i], v[i], a[i]};
      Integrate(dt, tau, a_des[i], &s);
      x[i] = s.x_m;
      v[i] = s.v_mps;
      a[i] = s.a_mps2;
    }

    // Collide, eqs. (14)-(16), front to back.
    const double t_after = (k + 1) * dt;
    bool any_contact = false;
    for (int i = 1; i < n; ++i) {
      const double gap = BumperGap(x[i - 1], x[i], L[i - 1]);
      if (!(gap < contact_gap && v[i] > v[i - 1])) continue;
      if (!any_contact && trace) std::fill(b.contact_now.begin(), b.contact_now.end(), 0);
      any_contact = true;
      contact_now[i] = 1;
      const double impact = v[i] - v[i - 1];
      const CollisionOutcome c = Collide(mass[i - 1], v[i - 1], mass[i],
                                         v[i], prm.crash.restitution);
      v[i - 1] = std::max(0.0, c.v_pred_mps);
      v[i] = std::max(0.0, c.v_follower_mps);
      x[i] = x[i - 1] - L[i - 1] - contact_gap;
      ++out->contacts;
      const bool first = !pair_contacted[i];
      pair_contacted[i] = 1;
      if (first && !hit_by_follower[i]) {
        out->crash_records.push_back({i + 1, t_after, impact, c.energy_loss_j,
                                      type[i], type[i - 1]});
        ++out->crashes;
        out->energy_loss_j += c.energy_loss_j;
      }
      hit_by_follower[i - 1] = 1;
    }

    // Safety margins of the state after the step (TTC divides only when it
    // can be a new minimum: gap / closing < min  <=>  gap < min * closing).
    bool all_stopped = v[0] < v_stop;
    for (int i = 1; i < n; ++i) {
      const double gap = BumperGap(x[i - 1], x[i], L[i - 1]);
      min_gap = std::min(min_gap, gap);
      const double closing = v[i] - v[i - 1];
      const double g = std::max(gap, 0.0);
      if (closing > 0.0 && g < min_ttc * closing) min_ttc = std::min(min_ttc, g / closing);
      all_stopped = all_stopped && v[i] < v_stop;
    }
    out->steps = k + 1;
    if (trace) {
      if (!any_contact) std::fill(b.contact_now.begin(), b.contact_now.end(), 0);
      AppendTrace(trace, t_after, p, b.type, b.x, b.v, b.a, b.a_des, b.contact_now);
    }
    if (all_stopped) break;
  }

  out->min_gap_m = min_gap;
  out->min_ttc_s = min_ttc;
  if (controller) {
    const SolverCounters c = controller->counters();
    out->solver_solves = c.solves;
    out->solver_fallbacks = c.fallbacks;
    out->solver_evaluations = c.evaluations;
  }
}

IterationRecord RunIteration(const Params& params, Algorithm algorithm, double mpr,
                             uint64_t study_seed, uint64_t iteration) {
  Simulator sim(params);
  IterationRecord rec;
  sim.Run(algorithm, mpr, study_seed, iteration, &rec);
  return rec;
}

}  // namespace simcore
