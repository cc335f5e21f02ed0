// One record schema: the per-iteration and per-crash fields of the records
// (types.h's IterationRecord and CrashRecord), each defined once here with its
// name, kind, unit and meaning. Every place that copies a record field by
// field reads these tables: the simulator's reset of a record, the SQLite
// columns and statements (server/store/records.cc), the Slurm spool's codec
// (server/jobs/spool.cc), the API's JSON/CSV codec (server/api/record_codec.cc)
// and the OpenAPI schemas (server/api/openapi.cc). Adding a field is a member
// in types.h, a row here (in column order) and a migration adding the column
// (docs/architecture.md, "Adding a record field").
//
// Not in the tables: an iteration's key (`iteration`, which every codec writes
// with the study's other keys) and its crashes (child rows, CrashFields()).
#ifndef SIMCORE_RECORD_SCHEMA_H_
#define SIMCORE_RECORD_SCHEMA_H_

#include <climits>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <tuple>

#include "simcore/types.h"

namespace simcore {

// How a field is stored and written. The C++ type of the member follows from
// the kind (a mismatch does not compile).
enum class FieldKind : uint8_t {
  kInt,    // int: SQLite INTEGER, spool 4 bytes, JSON integer
  kInt64,  // int64_t: INTEGER, 8 bytes, integer
  kReal,   // double: REAL, 8 bytes (bits), JSON number (null if not finite)
  kRealOrNone,   // double, +infinity for "none": REAL or NULL, 8 bytes, number
                 // or null
  kRealOrNull,   // double, NaN for "not recorded" (a row stored before the
                 // field existed): REAL or NULL, 8 bytes, number or null
  kText,         // std::string: TEXT, 4-byte length + bytes, string
  kVehicleType,  // VehicleType: TEXT ("leader", "HV", "ICV"), 1 byte, string
};

inline constexpr int kNoMinimum = INT_MIN;

template <typename Record, typename T>
struct RecordField {
  using RecordType = Record;
  using ValueType = T;
  const char* name;  // column, JSON key, CSV header
  FieldKind kind;
  const char* unit;         // "-" when dimensionless
  const char* description;  // what it is (OpenAPI, docs)
  T Record::*member;
  T reset;                   // its value when an iteration starts
  int minimum = kNoMinimum;  // OpenAPI "minimum" of an integer field
};

namespace record_schema_internal {

template <FieldKind kind>
struct KindType;
template <>
struct KindType<FieldKind::kInt> {
  using type = int;
};
template <>
struct KindType<FieldKind::kInt64> {
  using type = int64_t;
};
template <>
struct KindType<FieldKind::kReal> {
  using type = double;
};
template <>
struct KindType<FieldKind::kRealOrNone> {
  using type = double;
};
template <>
struct KindType<FieldKind::kRealOrNull> {
  using type = double;
};
template <>
struct KindType<FieldKind::kText> {
  using type = std::string;
};
template <>
struct KindType<FieldKind::kVehicleType> {
  using type = VehicleType;
};

template <FieldKind kind, typename Record>
RecordField<Record, typename KindType<kind>::type> Field(
    const char* name, const char* unit, const char* description,
    typename KindType<kind>::type Record::*member,
    typename KindType<kind>::type reset = {}, int minimum = kNoMinimum) {
  return {name, kind, unit, description, member, reset, minimum};
}

}  // namespace record_schema_internal

// The fields of an iteration's record, in column order.
inline const auto& IterationFields() {
  using record_schema_internal::Field;
  using R = IterationRecord;
  static const auto kFields = std::make_tuple(
      Field<FieldKind::kInt64, R>(
          "stream_seed", "-",
          "the iteration's own random stream (from the study seed and the "
          "iteration)",
          &R::stream_seed),
      Field<FieldKind::kText, R>(
          "layout", "-", "cars 2..n, H (human) or I (automated)", &R::layout),
      Field<FieldKind::kInt, R>("crashes", "-", "recorded crashes", &R::crashes,
                                0, 0),
      Field<FieldKind::kReal, R>("energy_loss_j", "J",
                                 "kinetic energy lost, summed over the "
                                 "recorded crashes",
                                 &R::energy_loss_j),
      Field<FieldKind::kReal, R>(
          "min_gap_m", "m", "the smallest bumper gap over all pairs and steps",
          &R::min_gap_m, std::numeric_limits<double>::infinity()),
      Field<FieldKind::kRealOrNone, R>(
          "min_ttc_s", "s",
          "the smallest gap / closing speed; null: no pair ever closed in",
          &R::min_ttc_s, kNoTtc),
      Field<FieldKind::kInt, R>("steps", "-", "steps simulated", &R::steps),
      Field<FieldKind::kInt, R>("contacts", "-",
                                "every contact, recorded as a crash or not",
                                &R::contacts),
      Field<FieldKind::kInt, R>("solver_solves", "-", "TKED: optimisations run",
                                &R::solver_solves),
      Field<FieldKind::kInt, R>("solver_fallbacks", "-",
                                "TKED: car-steps that fell back to SD",
                                &R::solver_fallbacks),
      Field<FieldKind::kInt64, R>("solver_evaluations", "-",
                                  "TKED: cost evaluations over all solves",
                                  &R::solver_evaluations),
      // The surrogate safety measures (migrations/0007, docs/model.md
      // section 7b); null in the rows stored before them.
      Field<FieldKind::kRealOrNull, R>(
          "tet_s", "s",
          "time exposed to TTC <= ssm.ttc_threshold_s, summed over the pairs "
          "(Minderhoud & Bovy 2001); null: not recorded",
          &R::tet_s, 0.0),
      Field<FieldKind::kRealOrNull, R>(
          "tit_s2", "s^2",
          "time-integrated TTC below ssm.ttc_threshold_s, summed over the "
          "pairs (Minderhoud & Bovy 2001); null: not recorded",
          &R::tit_s2, 0.0),
      Field<FieldKind::kRealOrNull, R>(
          "drac_max_mps2", "m/s^2",
          "the largest closing speed^2 / (2 gap) over all pairs and steps; "
          "null: not recorded",
          &R::drac_max_mps2, 0.0),
      Field<FieldKind::kRealOrNone, R>(
          "mttc_min_s", "s",
          "the smallest MTTC (Ozbay et al. 2008, with the accelerations); "
          "null: no pair on course to meet, or not recorded (tet_s null)",
          &R::mttc_min_s, kNoTtc));
  return kFields;
}

// The fields of a crash, in column order.
inline const auto& CrashFields() {
  using record_schema_internal::Field;
  using C = CrashRecord;
  static const auto kFields = std::make_tuple(
      Field<FieldKind::kInt, C>(
          "car", "-", "the striking car i of the pair (i-1, i)", &C::car, 0, 2),
      Field<FieldKind::kReal, C>(
          "time_s", "s", "t of the step whose update made contact", &C::time_s),
      Field<FieldKind::kReal, C>("impact_speed_mps", "m/s",
                                 "v_i - v_{i-1} before contact",
                                 &C::impact_speed_mps),
      Field<FieldKind::kReal, C>("energy_loss_j", "J",
                                 "kinetic energy lost, eq. (16)",
                                 &C::energy_loss_j),
      Field<FieldKind::kVehicleType, C>("striker_type", "-", "car i's type",
                                        &C::striker_type),
      Field<FieldKind::kVehicleType, C>("struck_type", "-", "car i-1's type",
                                        &C::struck_type),
      // migrations/0007, docs/model.md section 7b; null before it.
      Field<FieldKind::kRealOrNull, C>(
          "delta_v_front_mps", "m/s",
          "car i-1's change of speed from the impulse with restitution; "
          "null: not recorded",
          &C::delta_v_front_mps),
      Field<FieldKind::kRealOrNull, C>(
          "delta_v_rear_mps", "m/s",
          "car i's change of speed from the impulse with restitution; null: "
          "not recorded",
          &C::delta_v_rear_mps),
      Field<FieldKind::kRealOrNull, C>(
          "injury_risk", "-",
          "the injury proxy of the larger delta-v (ssm.injury_*); null: not "
          "recorded",
          &C::injury_risk));
  return kFields;
}

// Calls fn(field) for every field of a table, in column order.
template <typename Fields, typename Fn>
void ForEachField(const Fields& fields, Fn&& fn) {
  std::apply([&](const auto&... f) { (fn(f), ...); }, fields);
}

template <typename Fields>
constexpr size_t FieldCount() {
  return std::tuple_size_v<std::decay_t<Fields>>;
}

// Sets every field of the table to its reset value (strings keep their
// capacity).
inline void ResetIterationFields(IterationRecord* r) {
  ForEachField(IterationFields(), [r](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::ValueType;
    if constexpr (std::is_same_v<T, std::string>) {
      (r->*f.member).clear();
    } else {
      r->*f.member = f.reset;
    }
  });
}

}  // namespace simcore

#endif  // SIMCORE_RECORD_SCHEMA_H_
