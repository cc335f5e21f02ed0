// Every parameter of the model (docs/model.md), grouped by part of the model
// (the section numbers are docs/model.md's). Each field: unit, default and what
// it means. The valid ranges, and the relations between fields (min <= max of a
// clamp, dt < tau, blocks <= H, ...), live only in the parameter registry
// (param_registry.h, simcore/src/param_registry.cc), which also gives each
// field a dotted key ("hv.reaction_time_s.mean") for overrides; `platoonlab
// params` lists keys, units, defaults and ranges.
#ifndef SIMCORE_PARAMS_H_
#define SIMCORE_PARAMS_H_

#include <vector>

namespace simcore {

// A normal distribution clamped to [min, max] (min(max(x, lo), hi), no redraw).
struct ClampedNormal {
  double mean;
  double sd;
  double min;
  double max;
};

struct UniformRange {
  double min;
  double max;
};

enum class HeadwayMode { kTime = 0, kDistance = 1 };
enum class HvReaction { kOnset = 0, kDelayed = 1 };
// The human driver model (hv.model; the driver catalogue,
// simcore/catalogue.h, holds one row per value): paper = the stimulus-response
// model of eq. (1) with the readings below; idm, gipps, ovm: the
// car-following models of docs/model.md section 4 ("Other driver models").
enum class HvModel { kPaper = 0, kIdm = 1, kGipps = 2, kOvm = 3 };
// What turns a car's brake lights on (docs/model.md section 4): its actual
// deceleration below the threshold, or any braking command (a_des < 0).
enum class BrakeLights { kActual = 0, kCommanded = 1 };
// How TKED predicts its HV neighbours (docs/tked.md section 1): at their
// current acceleration, or by the HV model (eq. (1) after the onset).
enum class TkedHvPrediction { kOpenLoop = 0, kHvModel = 1 };
// The algorithm that solves TKED's problem (the registry's choice list of
// tked.algorithm: lbfgs, slsqp, mma, ccsaq through NLopt; newton, TKED's own
// projected Gauss-Newton solver, docs/tked.md section 3).
enum class TkedAlgorithm {
  kLbfgs = 0,
  kSlsqp = 1,
  kMma = 2,
  kCcsaq = 3,
  kNewton = 4
};

// Sections 1-2: the platoon and what one iteration draws for it.
struct PlatoonParams {
  int n_vehicles = 11;                // [-] lead + followers
  UniformRange v0_kmh{100.0, 110.0};  // [km/h] one speed for the platoon
  // [s] (or [m], see mode), cars 2..n
  ClampedNormal headway{2.0, 0.3, 0.3, 6.0};
  HeadwayMode headway_mode = HeadwayMode::kTime;  // time: bumper gap = h * v0
};

struct VehicleParams {
  UniformRange mass_kg{900.0, 2500.0};  // [kg]
  double length_base_m = 3.5;           // [m] L at the lowest mass
  double length_span_m = 2.0;           // [m] L(max mass) - L(min mass)
  ClampedNormal max_decel_mps2{5.5, 0.6, 1.0, 9.81};  // [m/s^2] magnitude D_i
};

// Section 3: time, kinematics.
struct TimeParams {
  double dt_s = 0.1;         // [s] step
  double t_max_s = 60.0;     // [s] iteration cap
  double v_stop_mps = 1e-3;  // [m/s] every car below this ends the iteration
};

struct KinematicsParams {
  double tau_s = 0.5;       // [s] first-order actuator lag, eq. (13)
  double a_max_mps2 = 2.0;  // [m/s^2] upper clamp of every a_des
};

// Section 4, other driver models (hv.model = idm, gipps, ovm): each driver
// perceives through a buffer of what it saw RT_i ago (hv.reaction_time_s).
// IDM: Treiber, Hennecke & Helbing 2000, Table 1 (motorway).
struct IdmParams {
  double desired_speed_kmh = 120.0;      // [km/h] v0
  double time_headway_s = 1.6;           // [s] T
  double min_gap_m = 2.0;                // [m] s0
  double max_accel_mps2 = 0.73;          // [m/s^2] a
  double comfortable_decel_mps2 = 1.67;  // [m/s^2] b
  double delta = 4.0;                    // [-] acceleration exponent
};
// Gipps 1981: the published distributions of his simulations, per driver.
struct GippsParams {
  ClampedNormal max_accel_mps2{1.7, 0.3, 0.8, 2.6};    // [m/s^2] a_n
  double decel_to_accel = 2.0;                         // [-] b_n = -this a_n
  ClampedNormal effective_size_m{6.5, 0.3, 5.6, 7.4};  // [m] s_{n-1}
  // [km/h] V_n; Gipps' N(20, 3.2^2) m/s has its spread kept, its mean read
  // as a motorway's (docs/model.md section 4)
  ClampedNormal desired_speed_kmh{120.0, 11.52, 80.0, 160.0};
  double tau_s = 2.0 / 3.0;  // [s] Gipps' tau: the planning step of eq. (6)
};
// OVM: Bando et al. 1995, V(dx) = v_scale (tanh(c (dx - inflection)) +
// offset), dx the front-to-front headway, with their calibrated values.
struct OvmParams {
  double sensitivity_per_s = 2.0;  // [1/s] a
  double v_scale_mps = 16.8;       // [m/s]
  double c_per_m = 0.086;          // [1/m]
  double inflection_m = 25.0;      // [m]
  double offset = 0.913;           // [-]
};

// Section 4: the human driver.
struct HvParams {
  HvModel model = HvModel::kPaper;
  ClampedNormal reaction_time_s{1.1, 0.22, 0.1, 3.0};     // [s] RT_i
  ClampedNormal sensitivity_per_s{0.85, 0.2, 0.05, 3.0};  // [1/s] alpha_i
  double brake_light_threshold_mps2 = 0.5;  // [m/s^2] lights on when a < -this
  BrakeLights brake_lights = BrakeLights::kCommanded;
  // [rad/s] the reaction clock also starts when the predecessor's image grows
  // faster than this (width / gap^2 * closing speed); 0 = off
  double looming_threshold_radps = 0.0;
  HvReaction reaction = HvReaction::kOnset;
  IdmParams idm;
  GippsParams gipps;
  OvmParams ovm;
};

// Section 5: the automated cars.
struct IcvParams {
  int comm_delay_steps = 1;  // [steps] V2V latency
};

struct SdParams {
  double time_headway_s = 1.0;  // [s] T_thw of eq. (3)
  double eps_m = 1.0;           // [m] epsilon of eq. (3)
};

struct SmcParams {
  double c = 0.7;              // [-] lead weight C
  double omega_n_radps = 0.8;  // [rad/s] bandwidth
  double xi = 1.0;             // [-] damping ratio (eq. 5 takes sqrt(xi^2 - 1))
};

struct TkedParams {
  double horizon_s = 2.0;  // [s] prediction horizon; H = round(horizon / dt)
  int blocks = 4;          // [-] move-blocking segments per ICV
  double s_min_m = 0.05;   // [m] floor of the gap in F = m/(2s) dv^2
  double regularization = 1e-2;  // [kg s^2/m] weight of the sum of a_des^2
  // [-] NLopt evaluation cap per solve (then: SD fallback)
  int max_evaluations = 200;
  double xtol_rel = 1e-2;  // [-] NLopt relative tolerance on the plan
  double ftol_rel = 1e-4;  // [-] NLopt relative tolerance on the cost (0: off)
  int lbfgs_memory = 10;   // [-] L-BFGS stored correction pairs
  // The solver: TKED's own projected Gauss-Newton (the default), or NLopt's
  // algorithms. A stored study keeps the solver its configuration names (one
  // without the key ran lbfgs, simcore::LegacyParams), and a study that runs
  // no TKED keeps lbfgs (study::StudyDefaults), so that neither changes.
  TkedAlgorithm algorithm = TkedAlgorithm::kNewton;
  TkedHvPrediction hv_prediction = TkedHvPrediction::kHvModel;
};

// Section 5, the baselines of the literature (docs/model.md section 5).
// ACC: Plexe's constant-time-gap ACC (Rajamani eq. 6.18) behind its cruise
// control (Rajamani eq. 5.5), the smaller command wins.
struct AccParams {
  double time_gap_s = 1.5;         // [s] T
  double lambda_per_s = 0.1;       // [1/s] lambda, the spacing-error gain
  double standstill_m = 2.0;       // [m] s0, the gap at standstill
  double cc_gain_per_s = 1.0;      // [1/s] the cruise control's kp
  double cc_max_accel_mps2 = 1.5;  // [m/s^2] its bounds
  double cc_max_decel_mps2 = 1.5;
};

// CACC_PATH: SMC's kernel (Rajamani eq. 7.39) with Plexe's gains and a
// constant spacing instead of the initial gap.
struct CaccPathParams {
  SmcParams gains{0.5, 0.2, 1.0};  // C1, omega_n [rad/s], xi
  double spacing_m = 5.0;          // [m] the constant desired gap
};

// CACC_PLOEG: Ploeg et al. (2011) as in Plexe, u integrated per step.
struct CaccPloegParams {
  double time_gap_s = 0.5;    // [s] h
  double kp_per_s2 = 0.2;     // [1/s^2] kp
  double kd_per_s = 0.7;      // [1/s] kd
  double standstill_m = 2.0;  // [m] r, the gap at standstill
};

// MS_ACC: SUMO's MSCFModel_ACC (Milanes & Shladover 2014/2016, Xiao et al.
// 2017/2018): speed, gap, gap-closing and collision-avoidance laws.
struct MsAccParams {
  double time_gap_s = 1.0;              // [s] SUMO's default tau
  double min_gap_m = 2.5;               // [m] SUMO's default minGap
  double speed_gain_per_s = -0.4;       // [1/s] speed control
  double gcc_gain_speed_per_s = 0.8;    // [1/s] gap closing, on dv
  double gcc_gain_space_per_s2 = 0.04;  // [1/s^2] gap closing, on e
  double gc_gain_speed_per_s = 0.07;    // [1/s] gap control, on dv
  double gc_gain_space_per_s2 = 0.23;   // [1/s^2] gap control, on e
  double ca_gain_speed_per_s = 0.23;    // [1/s] collision avoidance, on dv
  double ca_gain_space_per_s2 = 0.8;    // [1/s^2] collision avoidance, on e
  double speed_control_gap_m = 120.0;   // [m] speed control above this gap
  double gap_control_gap_m = 100.0;     // [m] gap control below it
  double override_mps = 2.0;  // [m/s] the safe-speed override's margin
};

// MS_CACC: SUMO's MSCFModel_CACC; behind a predecessor that sends nothing it
// is MS_ACC with acc_time_gap_s (SUMO's fallback).
struct MsCaccParams {
  double time_gap_s = 1.0;                // [s] SUMO's default tau
  double speed_gain_per_s = -0.4;         // [1/s] speed control
  double gcc_gain_gap = 0.005;            // [1/s per 0.1 s] gap closing, on e
  double gcc_gain_gap_dot = 0.05;         // [- per 0.1 s] gap closing, on e'
  double gc_gain_gap = 0.45;              // gap control, on e
  double gc_gain_gap_dot = 0.0125;        // gap control, on e'
  double ca_gain_gap = 0.45;              // collision avoidance, on e
  double ca_gain_gap_dot = 0.05;          // collision avoidance, on e'
  double acc_time_gap_s = 1.0;            // [s] the ACC fallback's time gap
  double speed_control_time_gap_s = 2.0;  // [s] speed control above
  double gap_control_time_gap_s = 1.5;    // [s] gap control below
  double override_mps = 2.0;  // [m/s] the safe-speed override's margin cap
};

// Section 6: collisions.
struct CrashParams {
  double contact_gap_m = 0.05;  // [m] contact when the gap falls below this
  double restitution = 0.0;     // [-] C_R of eqs. (14)-(15)
};

// Section 7: statistics.
struct StatsParams {
  // [kJ] width of the bins of the per-crash energy histogram
  double energy_bin_kj = 20.0;
  // [kJ] its upper edge; larger losses go to the last bin
  double energy_max_kj = 600.0;
};

// Section 7b: the surrogate safety measures (docs/model.md section 7b;
// simcore/ssm.h). They read the trajectory and change nothing in it.
struct SsmParams {
  // [s] TTC* of TET and TIT (Minderhoud & Bovy 2001; SUMO's SSM device's
  // default TTC threshold, 3 s)
  double ttc_threshold_s = 3.0;
  // [m/s^2] DRAC above which an iteration counts as a conflict in summary/2
  // (SUMO's SSM device's default DRAC threshold, 3 m/s^2)
  double drac_threshold_mps2 = 3.0;
  // [m/s] delta-v of 50 % risk of the injury proxy, P = 1 / (1 + (dv50 /
  // dv)^k): 71 mph, the scale of Joksch's (1993) fatality power law
  double injury_dv50_mps = 31.7398;
  int injury_shape = 4;  // [-] k: Joksch's exponent 4
};

// Scenarios (docs/model.md section 11): where the ICVs sit, a mixed fleet, the
// V2V channel's quality and the lead's manoeuvre. Every default is the paper's
// scenario and draws nothing: today's platoons keep their bits.

// icv.placement: which followers are the ICVs at a given MPR (section 11.1).
enum class IcvPlacement {
  kRandom = 0,     // the paper's: a random order, drawn per iteration
  kFront = 1,      // cars 2, 3, ...
  kBack = 2,       // cars n, n-1, ...
  kSpread = 3,     // evenly spaced over cars 2..n
  kClustered = 4,  // one contiguous block at a random place
  kExplicit = 5,   // the cars of icv.positions, in the order listed
};
// platoon.v0_distribution: how the platoon's initial speed is drawn.
enum class V0Distribution { kUniform = 0, kNormal = 1 };

struct ScenarioIcvParams {
  IcvPlacement placement = IcvPlacement::kRandom;
  std::vector<int> positions;  // [car numbers] icv.positions (explicit)
};

struct InitialSpeedParams {
  V0Distribution distribution = V0Distribution::kUniform;
  double mean_kmh = 105.0;  // [km/h] normal: clamped to platoon.v0_kmh
  double sd_kmh = 3.0;      // [km/h]
};

// A vehicle class of a mixed fleet (section 11.2): its own mass, length,
// maximum deceleration and, driven by a human, reaction time.
struct VehicleClassParams {
  UniformRange mass_kg;
  double length_base_m;  // [m] L at the lowest mass
  double length_span_m;  // [m] L(max mass) - L(min mass)
  ClampedNormal max_decel_mps2;
  ClampedNormal reaction_time_s;
};

// The shares of trucks and buses among cars 1..n (the rest are cars, drawn
// as section 2 says); 0 = no draw.
struct FleetParams {
  double truck_share = 0.0;  // [-]
  double bus_share = 0.0;    // [-]
  VehicleClassParams truck{{10000.0, 40000.0},
                           12.0,
                           4.5,
                           {3.0, 0.5, 1.5, 6.0},
                           {1.1, 0.22, 0.1, 3.0}};
  VehicleClassParams bus{{11000.0, 19000.0},
                         10.5,
                         3.0,
                         {3.5, 0.5, 1.5, 6.0},
                         {1.1, 0.22, 0.1, 3.0}};
};

// The V2V channel (section 11.3): latency per message and losses.
enum class V2vLatency { kFixed = 0, kUniform = 1, kNormal = 2, kTable = 3 };
enum class V2vLoss { kNone = 0, kBernoulli = 1, kGilbertElliott = 2 };

struct V2vParams {
  V2vLatency latency = V2vLatency::kFixed;  // fixed: icv.comm_delay_steps
  int latency_min_steps = 0;                // [steps] uniform, normal clamp
  int latency_max_steps = 5;                // [steps]
  double latency_mean_steps = 1.0;          // [steps] normal
  double latency_sd_steps = 0.5;            // [steps] normal
  // [-] table: weight of a latency of 0, 1, 2, ... steps (normalised)
  std::vector<double> latency_table;
  V2vLoss loss = V2vLoss::kNone;
  double loss_p = 0.0;  // [-] bernoulli: P(a message is lost)
  // Gilbert-Elliott: P(good -> bad), P(bad -> good) per message, and the loss
  // probability in each state.
  double ge_p_good_bad = 0.01;
  double ge_p_bad_good = 0.25;
  double ge_loss_good = 0.0;
  double ge_loss_bad = 1.0;
};

// The lead's manoeuvre (section 11.4).
enum class LeadManoeuvre {
  kStop = 0,       // the paper's: full braking at -D_1 to a stop
  kSlowTo = 1,     // braking at -D_1 down to lead.slow_to_kmh, then hold
  kPulse = 2,      // braking at lead.pulse_decel_mps2 for lead.pulse_s
  kStopAndGo = 3,  // a = -A sin(2 pi t / T)
  kProfile = 4,    // a(t) from the study's lead_profile
};

struct LeadParams {
  LeadManoeuvre manoeuvre = LeadManoeuvre::kStop;
  double slow_to_kmh = 50.0;         // [km/h]
  double pulse_decel_mps2 = 4.0;     // [m/s^2] magnitude
  double pulse_s = 2.0;              // [s]
  double wave_amplitude_mps2 = 2.0;  // [m/s^2] A
  double wave_period_s = 10.0;       // [s] T
  // profile: a(t) piecewise linear through (t_s[i], a_mps2[i]), the last value
  // after the last point; at most kMaxLeadProfilePoints points
  std::vector<double> profile_t_s;
  std::vector<double> profile_a_mps2;
};
inline constexpr int kMaxLeadProfilePoints = 10000;

struct Params {
  PlatoonParams platoon;
  VehicleParams vehicle;
  TimeParams time;
  KinematicsParams kinematics;
  HvParams hv;
  IcvParams icv;
  SdParams sd;
  SmcParams smc;
  TkedParams tked;
  // The literature's controllers (docs/model.md section 5).
  AccParams acc;
  CaccPathParams cacc_path;
  CaccPloegParams cacc_ploeg;
  MsAccParams ms_acc;
  MsCaccParams ms_cacc;
  CrashParams crash;
  StatsParams stats;
  SsmParams ssm;
  // Scenarios (section 11).
  ScenarioIcvParams placement;
  InitialSpeedParams v0;
  FleetParams fleet;
  V2vParams v2v;
  LeadParams lead;
};

}  // namespace simcore

#endif  // SIMCORE_PARAMS_H_
