#include "api/record_codec.h"

#include <cmath>

#include "simcore/format.h"

namespace platoonlab::api {
namespace {

using simcore::CrashRecord;
using simcore::IterationRecord;
using simcore::TraceSample;

Cell Int(int64_t v) { return v; }
Cell Type(simcore::VehicleType t) {
  return std::string_view(simcore::VehicleTypeName(t));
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
  static const std::vector<Column<CrashRecord>> kColumns = {
      {"car", [](const CrashRecord& c) { return Int(c.car); }},
      {"time_s", [](const CrashRecord& c) -> Cell { return c.time_s; }},
      {"impact_speed_mps",
       [](const CrashRecord& c) -> Cell { return c.impact_speed_mps; }},
      {"energy_loss_j",
       [](const CrashRecord& c) -> Cell { return c.energy_loss_j; }},
      {"striker_type",
       [](const CrashRecord& c) { return Type(c.striker_type); }},
      {"struck_type", [](const CrashRecord& c) { return Type(c.struck_type); }},
  };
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
  static const std::vector<Column<IterationRow>> kColumns = {
      {"algorithm",
       [](const IterationRow& r) -> Cell {
         return std::string_view(r.algorithm);
       }},
      {"mpr", [](const IterationRow& r) -> Cell { return r.mpr; }},
      {"mpr_index", [](const IterationRow& r) { return Int(r.mpr_index); }},
      {"iteration",
       [](const IterationRow& r) -> Cell { return r.record.iteration; }},
      {"stream_seed",
       [](const IterationRow& r) { return Int(r.record.stream_seed); }},
      {"layout",
       [](const IterationRow& r) -> Cell {
         return std::string_view(r.record.layout);
       }},
      {"crashes", [](const IterationRow& r) { return Int(r.record.crashes); }},
      {"energy_loss_j",
       [](const IterationRow& r) -> Cell { return r.record.energy_loss_j; }},
      {"min_gap_m",
       [](const IterationRow& r) -> Cell { return r.record.min_gap_m; }},
      {"min_ttc_s",
       [](const IterationRow& r) -> Cell { return r.record.min_ttc_s; }},
      {"steps", [](const IterationRow& r) { return Int(r.record.steps); }},
      {"contacts",
       [](const IterationRow& r) { return Int(r.record.contacts); }},
      {"solver_solves",
       [](const IterationRow& r) { return Int(r.record.solver_solves); }},
      {"solver_fallbacks",
       [](const IterationRow& r) { return Int(r.record.solver_fallbacks); }},
      {"solver_evaluations",
       [](const IterationRow& r) { return Int(r.record.solver_evaluations); }},
  };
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
