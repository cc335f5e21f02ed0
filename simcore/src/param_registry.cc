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
  std::string which;
  for (const DriverModelInfo& d : DriverModelCatalogue()) {
    names.emplace_back(d.name);
    if (!which.empty()) which += "; ";
    which += std::string(d.name) + ": " + d.description;
  }
  ParamInfo info{
      "hv.model",
      "-",
      "the human driver model (" + which + ")",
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

// A parameter added after studies were stored that changes none of their
// records' earlier columns: left out of a configuration's JSON at its default,
// so that summary/1 and request hashes read as before it existed.
ParamInfo OmittedAtDefault(ParamInfo info) {
  info.omitted_at_default = true;
  return info;
}

std::vector<ParamInfo> BuildRegistry() {
  return {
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
      // The literature's controllers (docs/model.md section 5): ACC,
      // CACC_PATH, CACC_PLOEG, MS_ACC, MS_CACC.
      OmittedAtDefault(PL_REAL("acc.time_gap_s", "s", acc.time_gap_s, 0, 10,
                               true, false,
                               "ACC: time gap T of the spacing policy T v + "
                               "s0 (Plexe's ACC, Rajamani eq. 6.18)")),
      OmittedAtDefault(PL_REAL("acc.lambda_per_s", "1/s", acc.lambda_per_s, 0,
                               10, true, false,
                               "ACC: lambda, the gain on the spacing error")),
      OmittedAtDefault(PL_REAL("acc.standstill_m", "m", acc.standstill_m, 0, 50,
                               false, false,
                               "ACC: s0, the gap kept at standstill")),
      OmittedAtDefault(PL_REAL("acc.cc_gain_per_s", "1/s", acc.cc_gain_per_s, 0,
                               10, true, false,
                               "ACC: gain kp of the cruise control that holds "
                               "the platoon's initial speed")),
      OmittedAtDefault(PL_REAL("acc.cc_max_accel_mps2", "m/s^2",
                               acc.cc_max_accel_mps2, 0, 10, false, false,
                               "ACC: the cruise control's largest "
                               "acceleration")),
      OmittedAtDefault(PL_REAL("acc.cc_max_decel_mps2", "m/s^2",
                               acc.cc_max_decel_mps2, 0, 20, false, false,
                               "ACC: the cruise control's largest "
                               "deceleration (magnitude)")),
      OmittedAtDefault(PL_REAL("cacc_path.c1", "-", cacc_path.gains.c, 0, 1,
                               false, true,
                               "CACC_PATH: weight C1 of the lead against the "
                               "predecessor (Rajamani eq. 7.39)")),
      OmittedAtDefault(PL_REAL("cacc_path.omega_n_radps", "rad/s",
                               cacc_path.gains.omega_n_radps, 0, 10, true,
                               false,
                               "CACC_PATH: controller bandwidth "
                               "omega_n")),
      OmittedAtDefault(PL_REAL("cacc_path.xi", "-", cacc_path.gains.xi, 1, 10,
                               false, false,
                               "CACC_PATH: damping ratio xi (>= 1)")),
      OmittedAtDefault(PL_REAL("cacc_path.spacing_m", "m", cacc_path.spacing_m,
                               0, 200, false, false,
                               "CACC_PATH: the constant desired gap")),
      OmittedAtDefault(PL_REAL("cacc_ploeg.time_gap_s", "s",
                               cacc_ploeg.time_gap_s, 0, 10, true, false,
                               "CACC_PLOEG: time gap h of the spacing policy "
                               "r + h v (Ploeg et al. 2011)")),
      OmittedAtDefault(PL_REAL("cacc_ploeg.kp_per_s2", "1/s^2",
                               cacc_ploeg.kp_per_s2, 0, 100, false, false,
                               "CACC_PLOEG: gain kp on the spacing error")),
      OmittedAtDefault(PL_REAL("cacc_ploeg.kd_per_s", "1/s",
                               cacc_ploeg.kd_per_s, 0, 100, false, false,
                               "CACC_PLOEG: gain kd on its rate")),
      OmittedAtDefault(PL_REAL("cacc_ploeg.standstill_m", "m",
                               cacc_ploeg.standstill_m, 0, 50, false, false,
                               "CACC_PLOEG: r, the gap kept at standstill")),
      OmittedAtDefault(PL_REAL("ms_acc.time_gap_s", "s", ms_acc.time_gap_s, 0,
                               10, true, false,
                               "MS_ACC: desired time gap (SUMO's tau)")),
      OmittedAtDefault(PL_REAL("ms_acc.min_gap_m", "m", ms_acc.min_gap_m, 0, 50,
                               false, false,
                               "MS_ACC, MS_CACC: SUMO's minGap, taken off the "
                               "bumper gap before the laws")),
      OmittedAtDefault(PL_REAL("ms_acc.speed_gain_per_s", "1/s",
                               ms_acc.speed_gain_per_s, -10, 0, false, true,
                               "MS_ACC: speed control gain on v - v0")),
      OmittedAtDefault(PL_REAL("ms_acc.gcc_gain_speed_per_s", "1/s",
                               ms_acc.gcc_gain_speed_per_s, 0, 10, false, false,
                               "MS_ACC: gap closing gain on v_p - v")),
      OmittedAtDefault(PL_REAL("ms_acc.gcc_gain_space_per_s2", "1/s^2",
                               ms_acc.gcc_gain_space_per_s2, 0, 10, false,
                               false,
                               "MS_ACC: gap closing gain on the spacing "
                               "error")),
      OmittedAtDefault(PL_REAL("ms_acc.gc_gain_speed_per_s", "1/s",
                               ms_acc.gc_gain_speed_per_s, 0, 10, false, false,
                               "MS_ACC: gap control gain on v_p - v")),
      OmittedAtDefault(PL_REAL("ms_acc.gc_gain_space_per_s2", "1/s^2",
                               ms_acc.gc_gain_space_per_s2, 0, 10, false, false,
                               "MS_ACC: gap control gain on the spacing "
                               "error")),
      OmittedAtDefault(PL_REAL("ms_acc.ca_gain_speed_per_s", "1/s",
                               ms_acc.ca_gain_speed_per_s, 0, 10, false, false,
                               "MS_ACC: collision avoidance gain on v_p - v")),
      OmittedAtDefault(PL_REAL("ms_acc.ca_gain_space_per_s2", "1/s^2",
                               ms_acc.ca_gain_space_per_s2, 0, 10, false, false,
                               "MS_ACC: collision avoidance gain on the "
                               "spacing error")),
      OmittedAtDefault(PL_REAL("ms_acc.speed_control_gap_m", "m",
                               ms_acc.speed_control_gap_m, 0, 1000, false,
                               false, "MS_ACC: speed control above this gap")),
      OmittedAtDefault(PL_REAL("ms_acc.gap_control_gap_m", "m",
                               ms_acc.gap_control_gap_m, 0, 1000, false, false,
                               "MS_ACC: gap control below this gap (at most "
                               "ms_acc.speed_control_gap_m)")),
      OmittedAtDefault(PL_REAL("ms_acc.override_mps", "m/s",
                               ms_acc.override_mps, 0, 50, false, false,
                               "MS_ACC: margin over SUMO's safe speed beyond "
                               "which the safe speed overrides")),
      OmittedAtDefault(PL_REAL("ms_cacc.time_gap_s", "s", ms_cacc.time_gap_s, 0,
                               10, true, false,
                               "MS_CACC: desired time gap (SUMO's tau)")),
      OmittedAtDefault(PL_REAL("ms_cacc.speed_gain_per_s", "1/s",
                               ms_cacc.speed_gain_per_s, -10, 0, false, true,
                               "MS_CACC: speed control gain on v - v0")),
      OmittedAtDefault(PL_REAL("ms_cacc.gcc_gain_gap", "1/s",
                               ms_cacc.gcc_gain_gap, 0, 10, false, false,
                               "MS_CACC: gap closing gain on e (a speed step "
                               "per 0.1 s)")),
      OmittedAtDefault(PL_REAL("ms_cacc.gcc_gain_gap_dot", "-",
                               ms_cacc.gcc_gain_gap_dot, 0, 10, false, false,
                               "MS_CACC: gap closing gain on e'")),
      OmittedAtDefault(PL_REAL("ms_cacc.gc_gain_gap", "1/s",
                               ms_cacc.gc_gain_gap, 0, 10, false, false,
                               "MS_CACC: gap control gain on e")),
      OmittedAtDefault(PL_REAL("ms_cacc.gc_gain_gap_dot", "-",
                               ms_cacc.gc_gain_gap_dot, 0, 10, false, false,
                               "MS_CACC: gap control gain on e'")),
      OmittedAtDefault(PL_REAL("ms_cacc.ca_gain_gap", "1/s",
                               ms_cacc.ca_gain_gap, 0, 10, false, false,
                               "MS_CACC: collision avoidance gain on e")),
      OmittedAtDefault(PL_REAL("ms_cacc.ca_gain_gap_dot", "-",
                               ms_cacc.ca_gain_gap_dot, 0, 10, false, false,
                               "MS_CACC: collision avoidance gain on e'")),
      OmittedAtDefault(PL_REAL("ms_cacc.acc_time_gap_s", "s",
                               ms_cacc.acc_time_gap_s, 0, 10, true, false,
                               "MS_CACC: time gap of its ACC fallback behind "
                               "a car that sends no V2V")),
      OmittedAtDefault(PL_REAL("ms_cacc.speed_control_time_gap_s", "s",
                               ms_cacc.speed_control_time_gap_s, 0, 100, false,
                               false,
                               "MS_CACC: speed control above this time gap")),
      OmittedAtDefault(PL_REAL("ms_cacc.gap_control_time_gap_s", "s",
                               ms_cacc.gap_control_time_gap_s, 0, 100, false,
                               false,
                               "MS_CACC: gap control below this time gap (at "
                               "most ms_cacc.speed_control_time_gap_s)")),
      OmittedAtDefault(PL_REAL("ms_cacc.override_mps", "m/s",
                               ms_cacc.override_mps, 0, 50, false, false,
                               "MS_CACC: cap of the margin over SUMO's safe "
                               "speed (the margin is min(this, gap))")),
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
      // The surrogate safety measures (docs/model.md section 7b).
      OmittedAtDefault(PL_REAL(
          "ssm.ttc_threshold_s", "s", ssm.ttc_threshold_s, 0, 60, true, false,
          "TTC* of TET and TIT: time and TTC deficit counted while TTC <= "
          "this (Minderhoud & Bovy 2001; 3 s as SUMO's SSM device)")),
      OmittedAtDefault(PL_REAL(
          "ssm.drac_threshold_mps2", "m/s^2", ssm.drac_threshold_mps2, 0, 20,
          true, false,
          "summary/2: an iteration whose drac_max_mps2 exceeds this counts "
          "as a conflict (3 m/s^2 as SUMO's SSM device)")),
      OmittedAtDefault(PL_REAL(
          "ssm.injury_dv50_mps", "m/s", ssm.injury_dv50_mps, 0, 200, true,
          false,
          "injury proxy P = 1 / (1 + (dv50 / delta_v)^k): the delta-v of 50 % "
          "risk (71 mph, Joksch 1993's scale)")),
      OmittedAtDefault(
          PL_INT("ssm.injury_shape", "-", ssm.injury_shape, 1, 20,
                 "injury proxy: the exponent k (4, Joksch 1993's power law)")),
  };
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
      {"ms_acc.speed_control_gap_m",
       {params.ms_acc.gap_control_gap_m, params.ms_acc.speed_control_gap_m}},
      {"ms_cacc.speed_control_time_gap_s",
       {params.ms_cacc.gap_control_time_gap_s,
        params.ms_cacc.speed_control_time_gap_s}},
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
