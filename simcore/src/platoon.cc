#include "simcore/platoon.h"

#include <algorithm>
#include <cmath>

#include "rng.h"

namespace simcore {
namespace {

double Clamp(double x, double lo, double hi) {
  return std::min(std::max(x, lo), hi);
}

double DrawClamped(Rng& rng, const ClampedNormal& d) {
  return Clamp(rng.Normal(d.mean, d.sd), d.min, d.max);
}

// The scenario's draws (docs/model.md section 11), each from a stream of its
// own and only when its key is away from the paper's default, after the
// paper's platoon is drawn: that platoon keeps its values.
void DrawScenario(const Params& params, int64_t stream_seed, Platoon* p) {
  const int n = p->n;
  p->placement = params.placement.placement;
  switch (params.placement.placement) {
    case IcvPlacement::kRandom:
    case IcvPlacement::kSpread:
      break;
    case IcvPlacement::kFront:
      for (int i = 0; i < n - 1; ++i) p->icv_order[i] = i + 2;
      break;
    case IcvPlacement::kBack:
      for (int i = 0; i < n - 1; ++i) p->icv_order[i] = n - i;
      break;
    case IcvPlacement::kClustered: {
      Rng cluster(IterationStreams::OwnSeed(
          static_cast<uint64_t>(stream_seed),
          static_cast<uint8_t>(StreamPurpose::kIcvCluster)));
      p->cluster_u = cluster.Uniform01();
      break;
    }
    case IcvPlacement::kExplicit:
      p->icv_order = params.placement.positions;
      break;
  }

  if (params.v0.distribution == V0Distribution::kNormal) {
    Rng speed(IterationStreams::OwnSeed(
        static_cast<uint64_t>(stream_seed),
        static_cast<uint8_t>(StreamPurpose::kInitialSpeed)));
    const ClampedNormal d{params.v0.mean_kmh, params.v0.sd_kmh,
                          params.platoon.v0_kmh.min, params.platoon.v0_kmh.max};
    const double v0 = DrawClamped(speed, d) / 3.6;
    // Time headways scale with the speed they were drawn for.
    if (params.platoon.headway_mode == HeadwayMode::kTime && p->v0_mps > 0.0) {
      for (int i = 1; i < n; ++i) p->gap_m[i] *= v0 / p->v0_mps;
    }
    p->v0_mps = v0;
  }

  p->vehicle_class.assign(n, VehicleClass::kCar);
  const FleetParams& fleet = params.fleet;
  if (fleet.truck_share > 0.0 || fleet.bus_share > 0.0) {
    // Per car, in order: its class, then (a truck or a bus) mass, max
    // deceleration and reaction time, all from the fleet's own stream.
    Rng classes(IterationStreams::OwnSeed(
        static_cast<uint64_t>(stream_seed),
        static_cast<uint8_t>(StreamPurpose::kFleetClasses)));
    for (int i = 0; i < n; ++i) {
      const double u = classes.Uniform01();
      const VehicleClassParams* c = nullptr;
      if (u < fleet.truck_share) {
        p->vehicle_class[i] = VehicleClass::kTruck;
        c = &fleet.truck;
      } else if (u < fleet.truck_share + fleet.bus_share) {
        p->vehicle_class[i] = VehicleClass::kBus;
        c = &fleet.bus;
      } else {
        continue;
      }
      p->mass_kg[i] = classes.Uniform(c->mass_kg.min, c->mass_kg.max);
      const double span = c->mass_kg.max - c->mass_kg.min;
      const double frac =
          span > 0.0 ? (p->mass_kg[i] - c->mass_kg.min) / span : 0.0;
      p->length_m[i] = c->length_base_m + c->length_span_m * frac;
      p->max_decel_mps2[i] = DrawClamped(classes, c->max_decel_mps2);
      const double rt = DrawClamped(classes, c->reaction_time_s);
      if (i > 0) p->reaction_time_s[i] = rt;
    }
  }
}

}  // namespace

int64_t IterationStreamSeed(uint64_t study_seed, uint64_t iteration) {
  uint64_t state = study_seed;
  const uint64_t a = SplitMix64(&state);
  uint64_t state2 =
      a ^ (iteration * 0xd1342543de82ef95ULL + 0x2545f4914f6cdd1dULL);
  return static_cast<int64_t>(SplitMix64(&state2) >> 1);
}

int IcvCount(int n_vehicles, double mpr) {
  return static_cast<int>(std::lround(mpr * (n_vehicles - 1)));
}

std::vector<VehicleType> Platoon::Types(int icv_count) const {
  std::vector<VehicleType> types(n, VehicleType::kHV);
  types[0] = VehicleType::kLeader;
  const int followers = n - 1;
  const int k = std::clamp(icv_count, 0, followers);
  if (placement == IcvPlacement::kSpread && k > 0) {
    // Evenly spaced: the j-th ICV at the middle of the j-th of k equal
    // stretches of the followers.
    for (int j = 0; j < k; ++j) {
      const int f = static_cast<int>((2 * j + 1) * followers / (2 * k));
      types[1 + f] = VehicleType::kICV;
    }
    return types;
  }
  if (placement == IcvPlacement::kClustered && k > 0) {
    const int start = std::min(
        followers - k, static_cast<int>(cluster_u * (followers - k + 1)));
    for (int j = 0; j < k; ++j) types[1 + start + j] = VehicleType::kICV;
    return types;
  }
  for (int j = 0; j < icv_count && j < static_cast<int>(icv_order.size());
       ++j) {
    types[icv_order[j] - 1] = VehicleType::kICV;
  }
  return types;
}

std::string LayoutString(const std::vector<VehicleType>& types) {
  std::string s;
  s.reserve(types.size());
  for (size_t i = 1; i < types.size(); ++i)
    s.push_back(VehicleTypeLetter(types[i]));
  return s;
}

Platoon DrawPlatoon(const Params& params, uint64_t study_seed,
                    uint64_t iteration) {
  Platoon p;
  const int n = params.platoon.n_vehicles;
  p.n = n;
  p.stream_seed = IterationStreamSeed(study_seed, iteration);
  IterationStreams streams(static_cast<uint64_t>(p.stream_seed));
  const VehicleParams& veh = params.vehicle;

  // Section 2, in this order: masses, max decelerations (vehicles), v0,
  // headways (geometry), RTs, sensitivities (drivers), ICV order (placement).
  Rng& vehicles = streams.For(StreamPurpose::kVehicles);
  p.mass_kg.resize(n);
  p.length_m.resize(n);
  for (int i = 0; i < n; ++i) {
    p.mass_kg[i] = vehicles.Uniform(veh.mass_kg.min, veh.mass_kg.max);
    const double span = veh.mass_kg.max - veh.mass_kg.min;
    const double frac =
        span > 0.0 ? (p.mass_kg[i] - veh.mass_kg.min) / span : 0.0;
    p.length_m[i] = veh.length_base_m + veh.length_span_m * frac;
  }
  p.max_decel_mps2.resize(n);
  for (int i = 0; i < n; ++i)
    p.max_decel_mps2[i] = DrawClamped(vehicles, veh.max_decel_mps2);

  Rng& geometry = streams.For(StreamPurpose::kGeometry);
  p.v0_mps =
      geometry.Uniform(params.platoon.v0_kmh.min, params.platoon.v0_kmh.max) /
      3.6;

  p.gap_m.assign(n, 0.0);
  for (int i = 1; i < n; ++i) {
    const double h = DrawClamped(geometry, params.platoon.headway);
    p.gap_m[i] =
        params.platoon.headway_mode == HeadwayMode::kTime ? h * p.v0_mps : h;
  }

  Rng& drivers = streams.For(StreamPurpose::kDrivers);
  p.reaction_time_s.assign(n, 0.0);
  for (int i = 1; i < n; ++i)
    p.reaction_time_s[i] = DrawClamped(drivers, params.hv.reaction_time_s);
  p.sensitivity_per_s.assign(n, 0.0);
  for (int i = 1; i < n; ++i) {
    p.sensitivity_per_s[i] = DrawClamped(drivers, params.hv.sensitivity_per_s);
  }

  // Fisher-Yates over cars 2..n.
  Rng& placement = streams.For(StreamPurpose::kIcvPlacement);
  p.icv_order.resize(n - 1);
  for (int i = 0; i < n - 1; ++i) p.icv_order[i] = i + 2;
  for (int i = n - 2; i > 0; --i) {
    const int j =
        static_cast<int>(placement.Below(static_cast<uint32_t>(i + 1)));
    std::swap(p.icv_order[i], p.icv_order[j]);
  }

  DrawScenario(params, p.stream_seed, &p);

  p.x0_m.assign(n, 0.0);
  for (int i = 1; i < n; ++i)
    p.x0_m[i] = p.x0_m[i - 1] - p.length_m[i - 1] - p.gap_m[i];
  return p;
}

}  // namespace simcore
