// Every parameter of the model (docs/model.md), grouped by part of the model
// (the section numbers are docs/model.md's). Each field: unit, default and what
// it means. The valid ranges, and the relations between fields (min <= max of a
// clamp, dt < tau, blocks <= H, ...), live only in the parameter registry
// (param_registry.h, simcore/src/param_registry.cc), which also gives each
// field a dotted key ("hv.reaction_time_s.mean") for overrides; `platoonlab
// params` lists keys, units, defaults and ranges.
#ifndef SIMCORE_PARAMS_H_
#define SIMCORE_PARAMS_H_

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
  // The solver: NLopt's algorithms (L-BFGS, the default), or TKED's own
  // projected Gauss-Newton (opt-in until it meets docs/tked.md's targets)
  TkedAlgorithm algorithm = TkedAlgorithm::kLbfgs;
  TkedHvPrediction hv_prediction = TkedHvPrediction::kHvModel;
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
  CrashParams crash;
  StatsParams stats;
};

}  // namespace simcore

#endif  // SIMCORE_PARAMS_H_
