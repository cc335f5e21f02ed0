#include "api/record_codec.h"

#include <cmath>
#include <type_traits>

#include "simcore/format.h"
#include "simcore/record_schema.h"

namespace platoonlab::api {
namespace {

using simcore::CrashRecord;
using simcore::IterationRecord;
using simcore::TraceSample;

Cell Int(int64_t v) { return v; }
Cell Type(simcore::VehicleType t) {
  return std::string_view(simcore::VehicleTypeName(t));
}

// A field of the record schema (simcore/record_schema.h) as a cell: integers,
// doubles (not finite: null / empty), strings and vehicle type names.
template <typename Field>
Cell FieldCell(const Field& f, const typename Field::RecordType& r) {
  using T = typename Field::ValueType;
  const T& v = r.*f.member;
  if constexpr (std::is_same_v<T, int> || std::is_same_v<T, int64_t>) {
    return Int(v);
  } else if constexpr (std::is_same_v<T, double>) {
    return v;
  } else if constexpr (std::is_same_v<T, std::string>) {
    return std::string_view(v);
  } else {
    static_assert(std::is_same_v<T, simcore::VehicleType>);
    return Type(v);
  }
}

// One column per field of the table, reading the record through `get`.
template <typename Row, typename Fields, typename Get>
void AppendFieldColumns(const Fields& fields, Get get,
                        std::vector<Column<Row>>* cols) {
  simcore::ForEachField(fields, [&](const auto& f) {
    cols->push_back(
        {f.name, [f, get](const Row& row) { return FieldCell(f, get(row)); }});
  });
}

}  // namespace

Json CellJson(const Cell& cell) {
  return std::visit(
      [](const auto& v) -> Json {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          return std::isfinite(v) ? Json(v) : Json(nullptr);
        } else if constexpr (std::is_same_v<T, std::string_view>) {
          return Json(std::string(v));
        } else {
          return Json(v);
        }
      },
      cell);
}

void AppendCsvCell(const Cell& cell, std::string* out) {
  std::visit(
      [out](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, double>) {
          if (std::isfinite(v)) *out += simcore::FormatNumber(v);
        } else if constexpr (std::is_same_v<T, std::string_view>) {
          out->append(v);
        } else if constexpr (std::is_same_v<T, bool>) {
          *out += v ? "true" : "false";
        } else {
          *out += std::to_string(v);
        }
      },
      cell);
}

Columns<CrashRecord> CrashRecordColumns() {
  static const std::vector<Column<CrashRecord>> kColumns = [] {
    std::vector<Column<CrashRecord>> cols;
    AppendFieldColumns<CrashRecord>(
        simcore::CrashFields(),
        [](const CrashRecord& c) -> const CrashRecord& { return c; }, &cols);
    return cols;
  }();
  return kColumns;
}

Columns<store::CrashRow> CrashRowColumns() {
  using store::CrashRow;
  static const std::vector<Column<CrashRow>> kColumns = [] {
    std::vector<Column<CrashRow>> cols = {
        {"algorithm",
         [](const CrashRow& r) -> Cell {
           return std::string_view(r.algorithm);
         }},
        {"mpr", [](const CrashRow& r) -> Cell { return r.mpr; }},
        {"mpr_index", [](const CrashRow& r) { return Int(r.mpr_index); }},
        {"iteration", [](const CrashRow& r) { return Int(r.iteration); }},
    };
    for (const Column<CrashRecord>& c : CrashRecordColumns()) {
      cols.push_back(
          {c.name, [get = c.get](const CrashRow& r) { return get(r.crash); }});
    }
    return cols;
  }();
  return kColumns;
}

Columns<store::IterationRow> IterationColumns() {
  using store::IterationRow;
  static const std::vector<Column<IterationRow>> kColumns = [] {
    std::vector<Column<IterationRow>> cols = {
        {"algorithm",
         [](const IterationRow& r) -> Cell {
           return std::string_view(r.algorithm);
         }},
        {"mpr", [](const IterationRow& r) -> Cell { return r.mpr; }},
        {"mpr_index", [](const IterationRow& r) { return Int(r.mpr_index); }},
        {"iteration",
         [](const IterationRow& r) -> Cell { return r.record.iteration; }},
    };
    AppendFieldColumns<IterationRow>(
        simcore::IterationFields(),
        [](const IterationRow& r) -> const IterationRecord& {
          return r.record;
        },
        &cols);
    return cols;
  }();
  return kColumns;
}

Columns<TraceSample> TraceSampleColumns() {
  static const std::vector<Column<TraceSample>> kColumns = {
      {"t", [](const TraceSample& t) -> Cell { return t.t_s; }},
      {"car", [](const TraceSample& t) { return Int(t.car); }},
      {"type", [](const TraceSample& t) { return Type(t.type); }},
      {"x", [](const TraceSample& t) -> Cell { return t.x_m; }},
      {"v", [](const TraceSample& t) -> Cell { return t.v_mps; }},
      {"a", [](const TraceSample& t) -> Cell { return t.a_mps2; }},
      {"a_des", [](const TraceSample& t) -> Cell { return t.a_des_mps2; }},
      {"gap", [](const TraceSample& t) -> Cell { return t.gap_m; }},
      {"crash", [](const TraceSample& t) -> Cell { return t.crash; }},
  };
  return kColumns;
}

}  // namespace platoonlab::api
