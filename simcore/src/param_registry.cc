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

// A parameter added after studies were stored that changes none of their
// records' earlier columns: left out of a configuration's JSON at its default,
// so that summary/1 and request hashes read as before it existed.
ParamInfo OmittedAtDefault(ParamInfo info) {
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

std::vector<ParamInfo> PaperRegistry() {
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
          "TKED: the solver: newton (TKED's projected Gauss-Newton, "
          "docs/tked.md section 3; the default), or NLopt's LD_LBFGS, "
          "LD_SLSQP, LD_MMA, LD_CCSAQ (all honour the bounds; a stored study "
          "keeps the one it names)"),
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

// Scenarios (docs/model.md section 11). Every key is left out of a
// configuration while at its default (the paper's scenario), so that stored
// configurations, summaries and request hashes keep their bytes.

// "2,5,9" -> numbers; false on an element that is not a finite number.
bool SplitNumbers(std::string_view text, std::vector<double>* out,
                  std::string* bad) {
  out->clear();
  size_t i = 0;
  while (i <= text.size()) {
    size_t j = text.find(',', i);
    if (j == std::string_view::npos) j = text.size();
    std::string_view item = text.substr(i, j - i);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item.empty() && j == text.size() && out->empty() && i == 0) break;
    double v = 0.0;
    const char* end = item.data() + item.size();
    auto r = std::from_chars(item.data(), end, v);
    if (item.empty() || r.ec != std::errc() || r.ptr != end ||
        !std::isfinite(v)) {
      *bad = std::string(item.substr(0, 20));
      return false;
    }
    out->push_back(v);
    i = j + 1;
  }
  return true;
}

std::string JoinNumbers(const std::vector<double>& values) {
  std::string s;
  for (size_t i = 0; i < values.size(); ++i) {
    if (i > 0) s += ",";
    s += FormatNumber(values[i]);
  }
  return s;
}

constexpr int kMaxCarNumber = 64;  // platoon.n_vehicles' upper bound
constexpr int kMaxLatencySteps = 50;

Status SetPositions(Params& p, std::string_view text) {
  std::vector<double> values;
  std::string bad;
  if (!SplitNumbers(text, &values, &bad)) {
    return Status::InvalidArgument(
        "icv.positions", "'" + bad +
                             "' is not a car number; expected a list of car "
                             "numbers 2..n such as \"2,5,9\"");
  }
  std::vector<int> cars;
  for (double v : values) {
    if (v != std::floor(v) || v < 2 || v > kMaxCarNumber) {
      return Status::InvalidArgument(
          "icv.positions", "car " + FormatNumber(v) +
                               " is outside the platoon: ICVs are followers, "
                               "cars 2..n (platoon.n_vehicles)");
    }
    const int car = static_cast<int>(v);
    for (int c : cars) {
      if (c == car) {
        return Status::InvalidArgument(
            "icv.positions", "car " + std::to_string(car) + " is listed twice");
      }
    }
    cars.push_back(car);
  }
  p.placement.positions = std::move(cars);
  return Status::Ok();
}

std::string GetPositions(const Params& p) {
  std::string s;
  for (size_t i = 0; i < p.placement.positions.size(); ++i) {
    if (i > 0) s += ",";
    s += std::to_string(p.placement.positions[i]);
  }
  return s;
}

Status SetLatencyTable(Params& p, std::string_view text) {
  std::vector<double> values;
  std::string bad;
  if (!SplitNumbers(text, &values, &bad)) {
    return Status::InvalidArgument(
        "v2v.latency_table",
        "'" + bad +
            "' is not a number; expected weights of a latency of 0, 1, 2, ... "
            "steps such as \"0.2,0.5,0.3\"");
  }
  if (values.size() > kMaxLatencySteps + 1) {
    return Status::InvalidArgument(
        "v2v.latency_table",
        std::to_string(values.size()) + " weights; at most " +
            std::to_string(kMaxLatencySteps + 1) + " (latencies 0.." +
            std::to_string(kMaxLatencySteps) + " steps)");
  }
  for (double v : values) {
    if (v < 0) {
      return Status::InvalidArgument(
          "v2v.latency_table",
          FormatNumber(v) + " is a negative weight; weights are >= 0");
    }
  }
  p.v2v.latency_table = std::move(values);
  return Status::Ok();
}

std::string GetLatencyTable(const Params& p) {
  return JoinNumbers(p.v2v.latency_table);
}

ParamInfo ListParam(std::string key, std::string unit, std::string desc,
                    std::string format, std::string (*get_text)(const Params&),
                    Status (*set_text)(Params&, std::string_view),
                    double (*count)(const Params&),
                    void (*clear)(Params&, double)) {
  ParamInfo info{std::move(key),
                 std::move(unit),
                 std::move(desc),
                 ParamKind::kList,
                 0,
                 1e9,
                 false,
                 false,
                 {},
                 count,
                 clear};
  info.get_text = get_text;
  info.set_text = set_text;
  info.list_format = std::move(format);
  return info;
}

// A vehicle class's keys under `KEY` (fleet.truck, fleet.bus).
#define PL_CLASS(KEY, FIELD, WHAT)                                             \
  PL_REAL(KEY ".mass_kg.min", "kg", FIELD.mass_kg.min, 0, 100000, true, false, \
          "lower bound of a " WHAT "'s mass, U(min, max)"),                    \
      PL_REAL(KEY ".mass_kg.max", "kg", FIELD.mass_kg.max, 0, 100000, true,    \
              false, "upper bound of a " WHAT "'s mass, U(min, max)"),         \
      PL_REAL(KEY ".length_base_m", "m", FIELD.length_base_m, 0, 50, true,     \
              false,                                                           \
              "a " WHAT "'s length at its lowest mass (linear in mass)"),      \
      PL_REAL(KEY ".length_span_m", "m", FIELD.length_span_m, 0, 50, false,    \
              false, "a " WHAT "'s length at its highest mass minus lowest"),  \
      PL_NORMAL(KEY ".max_decel_mps2", "m/s^2", FIELD.max_decel_mps2, 0, 20,   \
                "a " WHAT                                                      \
                "'s maximum deceleration (magnitude), N(mean, sd) "            \
                "clamped"),                                                    \
      PL_NORMAL(KEY ".reaction_time_s", "s", FIELD.reaction_time_s, 0, 10,     \
                "a human " WHAT                                                \
                " driver's reaction time, N(mean, sd) clamped")

std::vector<ParamInfo> ScenarioParams() {
  std::vector<ParamInfo> params = {
      PL_CHOICE(
          "icv.placement", placement.placement, IcvPlacement,
          ({"random", "front", "back", "spread", "clustered", "explicit"}),
          "which followers are the ICVs: random (the paper's, drawn per "
          "iteration), front (cars 2, 3, ...), back (cars n, n-1, ...), "
          "spread (evenly spaced), clustered (one block at a random "
          "place), explicit (icv.positions)"),
      ListParam(
          "icv.positions", "car",
          "icv.placement = explicit: the ICVs' car numbers in the order "
          "they become ICVs (at MPR m the first round(m (n - 1)))",
          "a list of car numbers 2..n, e.g. \"2,5,9\"", &GetPositions,
          &SetPositions,
          [](const Params& p) {
            return static_cast<double>(p.placement.positions.size());
          },
          [](Params& p, double) { p.placement.positions.clear(); }),
      PL_CHOICE("platoon.v0_distribution", v0.distribution, V0Distribution,
                ({"uniform", "normal"}),
                "the platoon's initial speed: uniform U(platoon.v0_kmh.min, "
                "max) (the paper's), or normal N(platoon.v0_kmh.mean, sd) "
                "clamped to [min, max]"),
      PL_REAL("platoon.v0_kmh.mean", "km/h", v0.mean_kmh, 0, 300, false, false,
              "mean of the initial speed (platoon.v0_distribution = normal)"),
      PL_REAL("platoon.v0_kmh.sd", "km/h", v0.sd_kmh, 0, 300, false, false,
              "standard deviation of the initial speed (normal)"),
      PL_REAL("fleet.truck_share", "-", fleet.truck_share, 0, 1, false, false,
              "share of trucks among cars 1..n, each car drawn on its own "
              "(independent of the ICV placement); 0 = no trucks"),
      PL_REAL("fleet.bus_share", "-", fleet.bus_share, 0, 1, false, false,
              "share of buses among cars 1..n (truck_share + bus_share <= 1)"),
      PL_CLASS("fleet.truck", fleet.truck, "truck"),
      PL_CLASS("fleet.bus", fleet.bus, "bus"),
      PL_CHOICE("v2v.latency", v2v.latency, V2vLatency,
                ({"fixed", "uniform", "normal", "table"}),
                "V2V latency per message: fixed (icv.comm_delay_steps, the "
                "paper's), uniform over v2v.latency_steps.min..max, normal "
                "round(N(mean, sd)) clamped to [min, max], or table "
                "(v2v.latency_table)"),
      PL_INT("v2v.latency_steps.min", "steps", v2v.latency_min_steps, 0,
             kMaxLatencySteps, "shortest V2V latency (uniform, normal)"),
      PL_INT("v2v.latency_steps.max", "steps", v2v.latency_max_steps, 0,
             kMaxLatencySteps, "longest V2V latency (uniform, normal)"),
      PL_REAL("v2v.latency_steps.mean", "steps", v2v.latency_mean_steps, 0,
              kMaxLatencySteps, false, false,
              "mean V2V latency (v2v.latency = normal)"),
      PL_REAL("v2v.latency_steps.sd", "steps", v2v.latency_sd_steps, 0,
              kMaxLatencySteps, false, false,
              "standard deviation of the V2V latency (normal)"),
      ListParam(
          "v2v.latency_table", "-",
          "v2v.latency = table: weights of a latency of 0, 1, 2, ... "
          "steps (a measured histogram; normalised)",
          "a list of weights >= 0, e.g. \"0.2,0.5,0.3\"", &GetLatencyTable,
          &SetLatencyTable,
          [](const Params& p) {
            return static_cast<double>(p.v2v.latency_table.size());
          },
          [](Params& p, double) { p.v2v.latency_table.clear(); }),
      PL_CHOICE("v2v.loss", v2v.loss, V2vLoss,
                ({"none", "bernoulli", "gilbert_elliott"}),
                "V2V packet loss per message: none (the paper's), bernoulli "
                "(each lost with v2v.loss_p), gilbert_elliott (a two-state "
                "burst channel, v2v.ge.*); a receiver holds the last message "
                "it got"),
      PL_REAL("v2v.loss_p", "-", v2v.loss_p, 0, 1, false, false,
              "bernoulli: probability that a message is lost"),
      PL_REAL("v2v.ge.p_good_bad", "-", v2v.ge_p_good_bad, 0, 1, false, false,
              "gilbert_elliott: per message, P(good -> bad)"),
      PL_REAL("v2v.ge.p_bad_good", "-", v2v.ge_p_bad_good, 0, 1, true, false,
              "gilbert_elliott: per message, P(bad -> good) (mean burst "
              "length 1 / this)"),
      PL_REAL("v2v.ge.loss_good", "-", v2v.ge_loss_good, 0, 1, false, false,
              "gilbert_elliott: loss probability in the good state"),
      PL_REAL("v2v.ge.loss_bad", "-", v2v.ge_loss_bad, 0, 1, false, false,
              "gilbert_elliott: loss probability in the bad state"),
      PL_CHOICE("lead.manoeuvre", lead.manoeuvre, LeadManoeuvre,
                ({"stop", "slow_to", "pulse", "stop_and_go", "profile"}),
                "what the lead does from t = 0: stop (full braking at -D_1, "
                "the paper's), slow_to (-D_1 down to lead.slow_to_kmh, then "
                "hold), pulse (lead.pulse_decel_mps2 for lead.pulse_s), "
                "stop_and_go (a = -A sin(2 pi t / T)), profile (the study's "
                "lead_profile)"),
      PL_REAL("lead.slow_to_kmh", "km/h", lead.slow_to_kmh, 0, 300, false,
              false, "slow_to: the speed the lead brakes down to"),
      PL_REAL("lead.pulse_decel_mps2", "m/s^2", lead.pulse_decel_mps2, 0, 20,
              true, false,
              "pulse: the lead's deceleration (magnitude; at most D_1)"),
      PL_REAL("lead.pulse_s", "s", lead.pulse_s, 0, 3600, true, false,
              "pulse: how long the lead brakes"),
      PL_REAL("lead.wave_amplitude_mps2", "m/s^2", lead.wave_amplitude_mps2, 0,
              20, true, false, "stop_and_go: the amplitude A of a(t)"),
      PL_REAL("lead.wave_period_s", "s", lead.wave_period_s, 0.1, 3600, false,
              false, "stop_and_go: the period T of a(t)"),
  };
  for (ParamInfo& p : params) p.omitted_at_default = true;
  return params;
}

std::vector<ParamInfo> BuildRegistry() {
  std::vector<ParamInfo> registry = PaperRegistry();
  for (ParamInfo& p : ScenarioParams()) registry.push_back(std::move(p));
  return registry;
}

}  // namespace

std::string ParamInfo::RangeText() const {
  if (kind == ParamKind::kList) return list_format;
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
  if (info.kind == ParamKind::kList) {
    // A list is set from its text; its number 0 is the empty list.
    if (value != 0.0) {
      return Status::InvalidArgument(
          info.key, "is a list; give it as text: " + info.list_format);
    }
    info.set(params, 0.0);
    return Status::Ok();
  }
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
  if (info->kind == ParamKind::kList) return info->set_text(params, text);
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

// The relations of the scenario keys (docs/model.md section 11).
Status ValidateScenario(const Params& params) {
  const int n = params.platoon.n_vehicles;
  const ScenarioIcvParams& pl = params.placement;
  if (pl.placement == IcvPlacement::kExplicit && pl.positions.empty()) {
    return Status::InvalidArgument(
        "icv.positions",
        "is required with icv.placement = explicit (a list "
        "of car numbers 2..n, e.g. \"2,5,9\")");
  }
  if (pl.placement != IcvPlacement::kExplicit && !pl.positions.empty()) {
    return Status::InvalidArgument(
        "icv.positions", "is given, but icv.placement is not explicit");
  }
  for (int car : pl.positions) {
    if (car > n) {
      return Status::InvalidArgument(
          "icv.positions",
          "car " + std::to_string(car) +
              " is outside the platoon: the followers are cars 2.." +
              std::to_string(n) +
              " (platoon.n_vehicles = " + std::to_string(n) + ")");
    }
  }
  const FleetParams& f = params.fleet;
  if (f.truck_share + f.bus_share > 1.0) {
    return Status::InvalidArgument(
        "fleet.bus_share", FormatNumber(f.bus_share) +
                               " + fleet.truck_share = " +
                               FormatNumber(f.truck_share) + " exceeds 1");
  }
  const std::pair<const char*, const VehicleClassParams*> classes[] = {
      {"fleet.truck", &f.truck}, {"fleet.bus", &f.bus}};
  for (const auto& [prefix, c] : classes) {
    const std::string key(prefix);
    if (c->mass_kg.min > c->mass_kg.max) {
      return Status::InvalidArgument(key + ".mass_kg.max",
                                     FormatNumber(c->mass_kg.max) +
                                         " is below the lower bound " +
                                         FormatNumber(c->mass_kg.min));
    }
    if (c->max_decel_mps2.min > c->max_decel_mps2.max) {
      return Status::InvalidArgument(key + ".max_decel_mps2.max",
                                     FormatNumber(c->max_decel_mps2.max) +
                                         " is below the lower bound " +
                                         FormatNumber(c->max_decel_mps2.min));
    }
    if (c->max_decel_mps2.min <= 0.0) {
      return Status::InvalidArgument(
          key + ".max_decel_mps2.min",
          "must be above 0 (every vehicle must be able to brake)");
    }
    if (c->reaction_time_s.min > c->reaction_time_s.max) {
      return Status::InvalidArgument(key + ".reaction_time_s.max",
                                     FormatNumber(c->reaction_time_s.max) +
                                         " is below the lower bound " +
                                         FormatNumber(c->reaction_time_s.min));
    }
  }
  const V2vParams& v2v = params.v2v;
  if (v2v.latency_min_steps > v2v.latency_max_steps) {
    return Status::InvalidArgument("v2v.latency_steps.max",
                                   std::to_string(v2v.latency_max_steps) +
                                       " is below the lower bound " +
                                       std::to_string(v2v.latency_min_steps));
  }
  if (v2v.latency == V2vLatency::kTable) {
    double sum = 0.0;
    for (double w : v2v.latency_table) sum += w;
    if (!(sum > 0.0)) {
      return Status::InvalidArgument(
          "v2v.latency_table",
          "is required with v2v.latency = table, with a weight above 0 "
          "(e.g. \"0.2,0.5,0.3\" for 0, 1, 2 steps)");
    }
  } else if (!v2v.latency_table.empty()) {
    return Status::InvalidArgument("v2v.latency_table",
                                   "is given, but v2v.latency is not table");
  }
  const LeadParams& lead = params.lead;
  const size_t points = lead.profile_t_s.size();
  if (lead.manoeuvre == LeadManoeuvre::kProfile && points == 0) {
    return Status::InvalidArgument("lead_profile",
                                   "is required with lead.manoeuvre = profile");
  }
  if (lead.manoeuvre != LeadManoeuvre::kProfile && points > 0) {
    return Status::InvalidArgument(
        "lead_profile", "is given, but lead.manoeuvre is not profile");
  }
  return CheckLeadProfile(lead.profile_t_s, lead.profile_a_mps2);
}

Status CheckLeadProfile(const std::vector<double>& t_s,
                        const std::vector<double>& a_mps2) {
  if (t_s.size() != a_mps2.size()) {
    return Status::InvalidArgument("lead_profile",
                                   std::to_string(t_s.size()) + " times but " +
                                       std::to_string(a_mps2.size()) +
                                       " accelerations; one of each per point");
  }
  if (t_s.size() > static_cast<size_t>(kMaxLeadProfilePoints)) {
    return Status::InvalidArgument(
        "lead_profile", std::to_string(t_s.size()) + " points; at most " +
                            std::to_string(kMaxLeadProfilePoints));
  }
  for (size_t i = 0; i < t_s.size(); ++i) {
    const std::string at = " (point " + std::to_string(i + 1) + ")";
    if (!std::isfinite(t_s[i]) || t_s[i] < 0 || t_s[i] > 3600) {
      return Status::InvalidArgument(
          "lead_profile.t_s",
          FormatNumber(t_s[i]) + " is outside the valid range [0, 3600]" + at);
    }
    if (i > 0 && !(t_s[i] > t_s[i - 1])) {
      return Status::InvalidArgument(
          "lead_profile.t_s", FormatNumber(t_s[i]) + " does not follow " +
                                  FormatNumber(t_s[i - 1]) +
                                  ": times must increase" + at);
    }
    if (!std::isfinite(a_mps2[i]) || a_mps2[i] < -20 || a_mps2[i] > 10) {
      return Status::InvalidArgument(
          "lead_profile.a_mps2", FormatNumber(a_mps2[i]) +
                                     " is outside the valid range [-20, 10]" +
                                     at);
    }
  }
  return Status::Ok();
}

Status ValidateParams(const Params& params) {
  for (const ParamInfo& info : ParamRegistry()) {
    Params copy = params;
    Status s = info.kind == ParamKind::kList
                   ? info.set_text(copy, info.get_text(params))
                   : SetParamValue(copy, info, info.get(params));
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
  return ValidateScenario(params);
}

}  // namespace simcore
