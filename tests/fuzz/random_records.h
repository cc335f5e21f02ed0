// Random simcore records from a fuzzer's bytes: integers in the domain the
// simulator gives them (cars 2..n, counts >= 0, layouts of 'H' and 'I'), and
// doubles of any bit pattern (NaN, infinities, subnormals, -0), which the
// writers must all handle.
#ifndef PLATOONLAB_TESTS_FUZZ_RANDOM_RECORDS_H_
#define PLATOONLAB_TESTS_FUZZ_RANDOM_RECORDS_H_

#include <fuzzer/FuzzedDataProvider.h>

#include <bit>
#include <cstdint>
#include <string>

#include "simcore/types.h"

namespace platoonlab::fuzz {

inline double AnyDouble(FuzzedDataProvider& in) {
  switch (in.ConsumeIntegralInRange<int>(0, 3)) {
    case 0:
      return std::bit_cast<double>(in.ConsumeIntegral<uint64_t>());
    case 1:
      return in.ConsumeFloatingPoint<double>();
    case 2:
      return in.ConsumeFloatingPointInRange<double>(0.0, 1e6);
    default:
      return static_cast<double>(in.ConsumeIntegral<int16_t>());
  }
}

inline simcore::VehicleType AnyType(FuzzedDataProvider& in) {
  return static_cast<simcore::VehicleType>(
      in.ConsumeIntegralInRange<int>(0, 2));
}

inline simcore::CrashRecord AnyCrash(FuzzedDataProvider& in, int n_vehicles) {
  simcore::CrashRecord c;
  c.car = in.ConsumeIntegralInRange<int>(2, n_vehicles);
  c.time_s = AnyDouble(in);
  c.impact_speed_mps = AnyDouble(in);
  c.energy_loss_j = AnyDouble(in);
  c.striker_type = AnyType(in);
  c.struck_type = AnyType(in);
  return c;
}

inline simcore::IterationRecord AnyIteration(FuzzedDataProvider& in,
                                             int n_vehicles, int max_crashes) {
  simcore::IterationRecord r;
  r.iteration = in.ConsumeIntegral<uint64_t>();
  r.stream_seed = in.ConsumeIntegral<int64_t>();
  for (int car = 2; car <= n_vehicles; ++car) {
    r.layout += in.ConsumeBool() ? 'I' : 'H';
  }
  const int crashes = in.ConsumeIntegralInRange<int>(0, max_crashes);
  for (int i = 0; i < crashes; ++i) {
    r.crash_records.push_back(AnyCrash(in, n_vehicles));
  }
  r.crashes = crashes;
  r.energy_loss_j = 0.0;
  for (const auto& c : r.crash_records) r.energy_loss_j += c.energy_loss_j;
  r.min_gap_m = AnyDouble(in);
  r.min_ttc_s = in.ConsumeBool() ? simcore::kNoTtc : AnyDouble(in);
  r.steps = in.ConsumeIntegralInRange<int>(0, 1 << 24);
  r.contacts = in.ConsumeIntegralInRange<int>(crashes, crashes + 1000);
  r.solver_solves = in.ConsumeIntegralInRange<int>(0, 1 << 24);
  r.solver_fallbacks = in.ConsumeIntegralInRange<int>(0, 1 << 24);
  r.solver_evaluations =
      in.ConsumeIntegralInRange<int64_t>(0, int64_t{1} << 40);
  return r;
}

}  // namespace platoonlab::fuzz

#endif  // PLATOONLAB_TESTS_FUZZ_RANDOM_RECORDS_H_
