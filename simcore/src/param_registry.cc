#include "simcore/param_registry.h"

#include <charconv>
#include <cmath>
#include <system_error>

#include "simcore/catalogue.h"
#include "simcore/format.h"

namespace simcore {
namespace {

// One entry per parameter: key, unit, field of Params, range, description.
#define PL_REAL(KEY, UNIT, FIELD, LO, HI, LO_EX, HI_EX, DESC)         \
  ParamInfo {                                                         \
    KEY, UNIT, DESC, ParamKind::kReal, LO, HI, LO_EX, HI_EX, {},      \
        [](const Params& p) { return static_cast<double>(p.FIELD); }, \
        [](Params& p, double v) { p.FIELD = v; }                      \
  }
#define PL_INT(KEY, UNIT, FIELD, LO, HI, DESC)                        \
  ParamInfo {                                                         \
    KEY, UNIT, DESC, ParamKind::kInteger, LO, HI, false, false, {},   \
        [](const Params& p) { return static_cast<double>(p.FIELD); }, \
        [](Params& p, double v) { p.FIELD = static_cast<int>(v); }    \
  }
#define PL_CHOICE(KEY, FIELD, TYPE, CHOICES, DESC)                        \
  ParamInfo {                                                             \
    KEY, "-", DESC, ParamKind::kChoice, 0,                                \
        static_cast<double>(std::vector<std::string> CHOICES.size() - 1), \
        false, false, std::vector<std::string> CHOICES,                   \
        [](const Params&p) { return static_cast<double>(p.FIELD); },      \
        [](Params&p, double v) {                                          \
          p.FIELD = static_cast<TYPE>(static_cast<int>(v));               \
        }                                                                 \
  }
// A clamped normal: mean, sd, min, max under one prefix.
#define PL_NORMAL(KEY, UNIT, FIELD, LO, HI, WHAT)                          \
  PL_REAL(KEY ".mean", UNIT, FIELD.mean, LO, HI, false, false,             \
          "mean of " WHAT),                                                \
      PL_REAL(KEY ".sd", UNIT, FIELD.sd, 0, HI, false, false,              \
              "standard deviation of " WHAT),                              \
      PL_REAL(KEY ".min", UNIT, FIELD.min, LO, HI, false, false,           \
              "lower clamp of " WHAT " (min(max(x, lo), hi), no redraw)"), \
      PL_REAL(KEY ".max", UNIT, FIELD.max, LO, HI, false, false,           \
              "upper clamp of " WHAT)

// hv.model: its choices are the driver catalogue's rows.
ParamInfo HvModelParam() {
  std::vector<std::string> names;
  for (const DriverModelInfo& d : DriverModelCatalogue()) {
    names.emplace_back(d.name);
  }
  // One line: the rows' own descriptions are what `platoonlab algorithms`
  // and GET /api/v1/algorithms list.
  ParamInfo info{
      "hv.model",
      "-",
      "the human driver model: paper = eq. (1) (section 4); idm, gipps, ovm "
      "on a reaction-delay buffer (hv.idm.*, hv.gipps.*, hv.ovm.*); "
      "'platoonlab algorithms' describes each",
      ParamKind::kChoice,
      0,
      static_cast<double>(names.size() - 1),
      false,
      false,
      names,
      [](const Params& p) { return static_cast<double>(p.hv.model); },
      [](Params& p, double v) {
        p.hv.model = static_cast<HvModel>(static_cast<int>(v));
      }};
  info.omitted_at_default = true;
  return info;
}

// The parameters of the driver models beside the paper's (hv.model = idm,
// gipps, ovm; docs/model.md section 4): left out of a configuration while at
// their defaults, so that every stored configuration keeps its bytes.
std::vector<ParamInfo> DriverModelParams() {
  std::vector<ParamInfo> params = {
      PL_REAL("hv.idm.desired_speed_kmh", "km/h", hv.idm.desired_speed_kmh, 0,
              400, true, false,
              "IDM: desired speed v0 (Treiber et al. 2000: 120 km/h)"),
      PL_REAL("hv.idm.time_headway_s", "s", hv.idm.time_headway_s, 0, 10, false,
              false, "IDM: safe time headway T (1.6 s)"),
      PL_REAL("hv.idm.min_gap_m", "m", hv.idm.min_gap_m, 0, 50, false, false,
              "IDM: minimum (jam) gap s0 (2 m)"),
      PL_REAL("hv.idm.max_accel_mps2", "m/s^2", hv.idm.max_accel_mps2, 0, 10,
              true, false, "IDM: maximum acceleration a (0.73 m/s^2)"),
      PL_REAL("hv.idm.comfortable_decel_mps2", "m/s^2",
              hv.idm.comfortable_decel_mps2, 0, 20, true, false,
              "IDM: comfortable deceleration b (1.67 m/s^2)"),
      PL_REAL("hv.idm.delta", "-", hv.idm.delta, 0, 20, true, false,
              "IDM: acceleration exponent delta (4)"),
      PL_NORMAL("hv.gipps.max_accel_mps2", "m/s^2", hv.gipps.max_accel_mps2,
                0.01, 10,
                "a Gipps driver's maximum acceleration a_n, N(mean, sd) "
                "clamped (Gipps 1981: N(1.7, 0.3^2))"),
      PL_REAL("hv.gipps.decel_to_accel", "-", hv.gipps.decel_to_accel, 0, 20,
              true, false,
              "Gipps: a driver's hardest intended braking b_n = -this * a_n "
              "(2.0)"),
      PL_NORMAL(
          "hv.gipps.effective_size_m", "m", hv.gipps.effective_size_m, 0, 50,
          "a Gipps driver's predecessor's effective size s_{n-1} (length + "
          "margin), N(mean, sd) clamped (N(6.5, 0.3^2)); at least the "
          "predecessor's length"),
      PL_NORMAL("hv.gipps.desired_speed_kmh", "km/h",
                hv.gipps.desired_speed_kmh, 0.1, 400,
                "a Gipps driver's desired speed V_n, N(mean, sd) clamped "
                "(published N(20, 3.2^2) m/s; mean read as 120 km/h)"),
      PL_REAL("hv.gipps.tau_s", "s", hv.gipps.tau_s, 0, 10, true, false,
              "Gipps: tau, the step of the safe-speed rule (2/3 s)"),
      PL_REAL("hv.ovm.sensitivity_per_s", "1/s", hv.ovm.sensitivity_per_s, 0,
              100, true, false, "OVM: sensitivity a (Bando et al. 1995: 2)"),
      PL_REAL("hv.ovm.v_scale_mps", "m/s", hv.ovm.v_scale_mps, 0, 100, true,
              false,
              "OVM: V(dx) = this * (tanh(c (dx - inflection)) + offset) "
              "(16.8)"),
      PL_REAL("hv.ovm.c_per_m", "1/m", hv.ovm.c_per_m, 0, 10, true, false,
              "OVM: c of V(dx) (0.086)"),
      PL_REAL("hv.ovm.inflection_m", "m", hv.ovm.inflection_m, 0, 500, false,
              false, "OVM: inflection headway of V(dx), front to front (25 m)"),
      PL_REAL("hv.ovm.offset", "-", hv.ovm.offset, 0, 1, false, false,
              "OVM: offset of V(dx) (0.913)"),
  };
  for (ParamInfo& info : params) info.omitted_at_default = true;
  return params;
}

std::vector<ParamInfo> BuildRegistry() {
  std::vector<ParamInfo> registry = {
      PL_INT("platoon.n_vehicles", "-", platoon.n_vehicles, 2, 64,
             "cars in the platoon: car 1 is the lead, cars 2..n follow"),
      PL_REAL("platoon.v0_kmh.min", "km/h", platoon.v0_kmh.min, 0, 300, false,
              false, "lower bound of the platoon's initial speed, U(min, max)"),
      PL_REAL("platoon.v0_kmh.max", "km/h", platoon.v0_kmh.max, 0, 300, false,
              false, "upper bound of the platoon's initial speed, U(min, max)"),
      PL_NORMAL("platoon.headway", "s", platoon.headway, 0, 100,
                "the headway of cars 2..n, N(mean, sd) clamped (s, or m in "
                "distance mode)"),
      PL_CHOICE(
          "platoon.headway_mode", platoon.headway_mode, HeadwayMode,
          ({"time", "distance"}),
          "time: bumper gap = headway * v0 [s]; distance: gap = headway [m]"),
      PL_REAL("vehicle.mass_kg.min", "kg", vehicle.mass_kg.min, 0, 100000, true,
              false, "lower bound of each car's mass, U(min, max)"),
      PL_REAL("vehicle.mass_kg.max", "kg", vehicle.mass_kg.max, 0, 100000, true,
              false, "upper bound of each car's mass, U(min, max)"),
      PL_REAL(
          "vehicle.length_base_m", "m", vehicle.length_base_m, 0, 50, true,
          false,
          "car length at the lowest mass (length grows linearly with mass)"),
      PL_REAL("vehicle.length_span_m", "m", vehicle.length_span_m, 0, 50, false,
              false, "length at the highest mass minus length at the lowest"),
      PL_NORMAL("vehicle.max_decel_mps2", "m/s^2", vehicle.max_decel_mps2, 0,
                20,
                "each car's maximum deceleration D_i (magnitude), N(mean, sd) "
                "clamped"),
      HvModelParam(),
      PL_NORMAL(
          "hv.reaction_time_s", "s", hv.reaction_time_s, 0, 10,
          "an HV driver's perception-reaction time RT_i, N(mean, sd) clamped"),
      PL_NORMAL(
          "hv.sensitivity_per_s", "1/s", hv.sensitivity_per_s, 0, 10,
          "an HV driver's sensitivity alpha_i of eq. (1), N(mean, sd) clamped"),
      PL_REAL(
          "hv.brake_light_threshold_mps2", "m/s^2",
          hv.brake_light_threshold_mps2, 0, 10, false, false,
          "a car's brake lights come on when its acceleration is below -this "
          "(hv.brake_lights = actual)"),
      PL_CHOICE("hv.brake_lights", hv.brake_lights, BrakeLights,
                ({"actual", "commanded"}),
                "actual: lights on below -hv.brake_light_threshold_mps2 of "
                "actual acceleration; commanded: on whenever the car commands "
                "braking (a_des < 0)"),
      PL_REAL("hv.looming_threshold_radps", "rad/s", hv.looming_threshold_radps,
              0, 1, false, false,
              "an HV's reaction clock also starts when its predecessor's "
              "image expands faster than this (1.8 m width / gap^2 x closing "
              "speed); 0 = off"),
      PL_CHOICE(
          "hv.reaction", hv.reaction, HvReaction, ({"onset", "delayed"}),
          "onset: RT delays the start of eq. (1) after the predecessor's brake "
          "lights; delayed: RT is the delay inside eq. (1)"),
      PL_INT("icv.comm_delay_steps", "steps", icv.comm_delay_steps, 0, 50,
             "V2V latency: the lead's state and brake event arrive this many "
             "steps late"),
      // At least 1 ms: the shortest times of the model (reaction times,
      // actuator lag, V2V delay) are tenths of a second, which 1 ms resolves
      // a hundred times over; a finer step changes no result and only
      // multiplies the steps, TKED's horizon tables and the HV histories.
      PL_REAL("time.dt_s", "s", time.dt_s, 0.001, 1, false, false,
              "simulation step (10 Hz in the paper); must be below "
              "kinematics.tau_s"),
      PL_REAL(
          "time.t_max_s", "s", time.t_max_s, 1, 3600, false, false,
          "an iteration ends at this time if the cars have not all stopped"),
      PL_REAL("time.v_stop_mps", "m/s", time.v_stop_mps, 0, 5, true, false,
              "an iteration ends once every car is slower than this"),
      PL_REAL("kinematics.tau_s", "s", kinematics.tau_s, 0, 10, true, false,
              "first-order actuator lag tau of eqs. (12)-(13)"),
      PL_REAL("kinematics.a_max_mps2", "m/s^2", kinematics.a_max_mps2, 0, 10,
              false, false, "upper clamp of every desired acceleration"),
      PL_REAL("sd.time_headway_s", "s", sd.time_headway_s, 0, 10, false, false,
              "SD: time headway T_thw of the safe distance, eq. (3)"),
      PL_REAL("sd.eps_m", "m", sd.eps_m, 0, 50, false, false,
              "SD: standstill margin epsilon of the safe distance, eq. (3)"),
      PL_REAL(
          "smc.c", "-", smc.c, 0, 1, false, true,
          "SMC: weight C of the lead against the predecessor, eqs. (5), (7)"),
      PL_REAL("smc.omega_n_radps", "rad/s", smc.omega_n_radps, 0, 10, true,
              false, "SMC: controller bandwidth omega_n"),
      PL_REAL("smc.xi", "-", smc.xi, 1, 10, false, false,
              "SMC: damping ratio xi (>= 1: eq. (5) takes sqrt(xi^2 - 1))"),
      PL_REAL("tked.horizon_s", "s", tked.horizon_s, 0, 10, true, false,
              "TKED: prediction horizon of the MPC (H = round(horizon / dt) "
              "steps)"),
      PL_INT(
          "tked.blocks", "-", tked.blocks, 1, 50,
          "TKED: move-blocking segments per ICV over the horizon (at most H)"),
      PL_REAL("tked.s_min_m", "m", tked.s_min_m, 0, 1, true, false,
              "TKED: floor of the gap s in F = m / (2 max(s, s_min)) dv^2"),
      PL_REAL("tked.regularization", "kg s^2/m", tked.regularization, 0, 1000,
              false, false,
              "TKED: weight of the squared desired accelerations (summed over "
              "the steps)"),
      PL_INT("tked.max_evaluations", "-", tked.max_evaluations, 1, 100000,
             "TKED: cap on cost evaluations per solve (then: fallback to SD)"),
      PL_REAL("tked.xtol_rel", "-", tked.xtol_rel, 0, 1, true, true,
              "TKED: NLopt's relative tolerance on the plan"),
      PL_REAL("tked.ftol_rel", "-", tked.ftol_rel, 0, 1, false, true,
              "TKED: NLopt's relative tolerance on the cost (0: off)"),
      PL_INT(
          "tked.lbfgs_memory", "-", tked.lbfgs_memory, 1, 100,
          "TKED: correction pairs stored by L-BFGS (NLopt's vector storage)"),
      PL_CHOICE(
          "tked.algorithm", tked.algorithm, TkedAlgorithm,
          ({"lbfgs", "slsqp", "mma", "ccsaq", "newton"}),
          "TKED: the solver: NLopt's LD_LBFGS (default), LD_SLSQP, LD_MMA, "
          "LD_CCSAQ, or newton (TKED's projected Gauss-Newton, docs/tked.md "
          "section 3; all honour the bounds)"),
      PL_CHOICE("tked.hv_prediction", tked.hv_prediction, TkedHvPrediction,
                ({"open_loop", "hv_model"}),
                "TKED: its HV neighbours predicted at their current "
                "acceleration (open_loop) or by eq. (1) after a fixed onset "
                "(hv_model, population-mean reaction time and sensitivity)"),
      PL_REAL("crash.contact_gap_m", "m", crash.contact_gap_m, 0, 1, true,
              false,
              "a contact happens when the gap falls below this while closing"),
      PL_REAL("crash.restitution", "-", crash.restitution, 0, 1, false, false,
              "coefficient of restitution C_R of eqs. (14)-(15)"),
      PL_REAL("stats.energy_bin_kj", "kJ", stats.energy_bin_kj, 0, 10000, true,
              false,
              "width of the bins of the per-crash energy-loss histogram"),
      PL_REAL("stats.energy_max_kj", "kJ", stats.energy_max_kj, 0, 100000, true,
              false,
              "upper edge of the energy histogram; larger losses count in the "
              "last bin"),
  };
  // The driver models' keys after the paper's driver's (hv.reaction).
  std::vector<ParamInfo> drivers = DriverModelParams();
  for (auto it = registry.begin(); it != registry.end(); ++it) {
    if (it->key == "hv.reaction") {
      registry.insert(it + 1, drivers.begin(), drivers.end());
      break;
    }
  }
  return registry;
}

}  // namespace

std::string ParamInfo::RangeText() const {
  if (kind == ParamKind::kChoice) {
    std::string s = "one of ";
    for (size_t i = 0; i < choices.size(); ++i) {
      if (i > 0) s += ", ";
      s += choices[i];
    }
    return s;
  }
  std::string s = min_exclusive ? "(" : "[";
  s += FormatNumber(min) + ", " + FormatNumber(max);
  s += max_exclusive ? ")" : "]";
  if (kind == ParamKind::kInteger) s += ", a whole number";
  return s;
}

std::string ParamInfo::FormatValue(double value) const {
  if (kind == ParamKind::kChoice) {
    const int i = static_cast<int>(value);
    return i >= 0 && i < static_cast<int>(choices.size()) ? choices[i] : "?";
  }
  return FormatNumber(value);
}

const std::vector<ParamInfo>& ParamRegistry() {
  static const std::vector<ParamInfo> registry = BuildRegistry();
  return registry;
}

std::span<const LegacyParam> LegacyParams() {
  static constexpr LegacyParam kLegacy[] = {
      {"hv.brake_lights", static_cast<double>(BrakeLights::kActual)},
      {"hv.looming_threshold_radps", 0.0},
      {"tked.hv_prediction", static_cast<double>(TkedHvPrediction::kOpenLoop)},
      // Every stored configuration names its solver; one without the key
      // predates the choice and ran NLopt's L-BFGS.
      {"tked.algorithm", static_cast<double>(TkedAlgorithm::kLbfgs)},
  };
  return kLegacy;
}

const ParamInfo* FindParam(std::string_view key) {
  for (const ParamInfo& p : ParamRegistry()) {
    if (p.key == key) return &p;
  }
  return nullptr;
}

Status SetParamValue(Params& params, const ParamInfo& info, double value) {
  const bool integral = std::isfinite(value) && value == std::floor(value);
  const bool in_range =
      std::isfinite(value) &&
      (info.min_exclusive ? value > info.min : value >= info.min) &&
      (info.max_exclusive ? value < info.max : value <= info.max);
  if (!in_range || (info.kind != ParamKind::kReal && !integral)) {
    return Status::InvalidArgument(
        info.key, FormatNumber(value) + " is outside the valid range " +
                      info.RangeText());
  }
  info.set(params, value);
  return Status::Ok();
}

Status SetParamChoice(Params& params, const ParamInfo& info,
                      std::string_view name) {
  for (size_t i = 0; i < info.choices.size(); ++i) {
    if (info.choices[i] == name) {
      info.set(params, static_cast<double>(i));
      return Status::Ok();
    }
  }
  std::string message = "'";
  message.append(name.substr(0, 40));  // a request's value, cut short
  message += "' is not valid; expected ";
  message += info.RangeText();
  return Status::InvalidArgument(info.key, std::move(message));
}

Status SetParamFromText(Params& params, std::string_view key,
                        std::string_view text) {
  const ParamInfo* info = FindParam(key);
  if (!info) {
    return Status::InvalidArgument(
        std::string(key), "unknown parameter (see 'platoonlab params')");
  }
  if (info->kind == ParamKind::kChoice)
    return SetParamChoice(params, *info, text);
  double value = 0.0;
  const char* end = text.data() + text.size();
  auto r = std::from_chars(text.data(), end, value);
  if (text.empty() || r.ec != std::errc() || r.ptr != end ||
      !std::isfinite(value)) {
    std::string message = "'";
    message.append(text.substr(0, 40));
    message += "' is not a number; expected ";
    message += info->RangeText();
    return Status::InvalidArgument(info->key, std::move(message));
  }
  return SetParamValue(params, *info, value);
}

Status ValidateParams(const Params& params) {
  for (const ParamInfo& info : ParamRegistry()) {
    Params copy = params;
    Status s = SetParamValue(copy, info, info.get(params));
    if (!s.ok()) return s;
  }
  auto ordered = [](const char* key, double lo, double hi) {
    return lo <= hi ? Status::Ok()
                    : Status::InvalidArgument(
                          key, FormatNumber(hi) + " is below the lower bound " +
                                   FormatNumber(lo));
  };
  const std::pair<const char*, std::pair<double, double>> pairs[] = {
      {"platoon.v0_kmh.max",
       {params.platoon.v0_kmh.min, params.platoon.v0_kmh.max}},
      {"platoon.headway.max",
       {params.platoon.headway.min, params.platoon.headway.max}},
      {"vehicle.mass_kg.max",
       {params.vehicle.mass_kg.min, params.vehicle.mass_kg.max}},
      {"vehicle.max_decel_mps2.max",
       {params.vehicle.max_decel_mps2.min, params.vehicle.max_decel_mps2.max}},
      {"hv.reaction_time_s.max",
       {params.hv.reaction_time_s.min, params.hv.reaction_time_s.max}},
      {"hv.sensitivity_per_s.max",
       {params.hv.sensitivity_per_s.min, params.hv.sensitivity_per_s.max}},
      {"hv.gipps.max_accel_mps2.max",
       {params.hv.gipps.max_accel_mps2.min,
        params.hv.gipps.max_accel_mps2.max}},
      {"hv.gipps.effective_size_m.max",
       {params.hv.gipps.effective_size_m.min,
        params.hv.gipps.effective_size_m.max}},
      {"hv.gipps.desired_speed_kmh.max",
       {params.hv.gipps.desired_speed_kmh.min,
        params.hv.gipps.desired_speed_kmh.max}},
  };
  for (const auto& [key, range] : pairs) {
    Status s = ordered(key, range.first, range.second);
    if (!s.ok()) return s;
  }
  if (params.vehicle.max_decel_mps2.min <= 0.0) {
    return Status::InvalidArgument(
        "vehicle.max_decel_mps2.min",
        "must be above 0 (every car must be able to brake)");
  }
  if (params.time.dt_s >= params.kinematics.tau_s) {
    return Status::InvalidArgument(
        "time.dt_s", FormatNumber(params.time.dt_s) +
                         " must be below kinematics.tau_s = " +
                         FormatNumber(params.kinematics.tau_s) +
                         " (eq. (13) is stable only for dt < tau)");
  }
  if (params.time.t_max_s < params.time.dt_s) {
    return Status::InvalidArgument("time.t_max_s",
                                   "must be at least time.dt_s");
  }
  if (params.stats.energy_bin_kj > params.stats.energy_max_kj) {
    return Status::InvalidArgument("stats.energy_bin_kj",
                                   "must not exceed stats.energy_max_kj");
  }
  if (params.stats.energy_max_kj / params.stats.energy_bin_kj > 10000) {
    return Status::InvalidArgument("stats.energy_bin_kj",
                                   "gives more than 10000 histogram bins");
  }
  const long horizon_steps =
      std::lround(params.tked.horizon_s / params.time.dt_s);
  if (horizon_steps < 1) {
    return Status::InvalidArgument("tked.horizon_s",
                                   FormatNumber(params.tked.horizon_s) +
                                       " is shorter than one step (time.dt_s)");
  }
  if (params.tked.blocks > horizon_steps) {
    return Status::InvalidArgument(
        "tked.blocks",
        std::to_string(params.tked.blocks) + " exceeds the " +
            std::to_string(horizon_steps) +
            " steps of the horizon (tked.horizon_s / time.dt_s)");
  }
  if (params.time.t_max_s / params.time.dt_s > 1e6) {
    return Status::InvalidArgument("time.t_max_s",
                                   "gives more than 10^6 steps");
  }
  return Status::Ok();
}

}  // namespace simcore
