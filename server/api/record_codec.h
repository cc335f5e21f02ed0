// The one codec of the records the API lists: a column table per record type
// (name + value of each field, in order), written as JSON objects and as CSV
// rows from the same table. /iterations, /crashes and /trajectory use it, so
// their JSON and CSV never disagree on a field's name, order or format.
#ifndef PLATOONLAB_API_RECORD_CODEC_H_
#define PLATOONLAB_API_RECORD_CODEC_H_

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "api/summary_json.h"
#include "simcore/types.h"
#include "store/study_store.h"

namespace platoonlab::api {

// One field's value. A double that is not finite is JSON null and an empty
// CSV field; other doubles are written the shortest way that reads back.
using Cell = std::variant<int64_t, uint64_t, double, bool, std::string_view>;

template <typename Row>
struct Column {
  const char* name;
  std::function<Cell(const Row&)> get;  // may point into the row
};

template <typename Row>
using Columns = std::span<const Column<Row>>;

// /iterations: the point and every scalar of the iteration's record.
Columns<store::IterationRow> IterationColumns();
// A crash as recorded (the crashes of a /trajectory).
Columns<simcore::CrashRecord> CrashRecordColumns();
// /crashes: the point, the iteration, then CrashRecordColumns().
Columns<store::CrashRow> CrashRowColumns();
// The samples of a /trajectory.
Columns<simcore::TraceSample> TraceSampleColumns();

Json CellJson(const Cell& cell);
void AppendCsvCell(const Cell& cell, std::string* out);

template <typename Row>
Json RowJson(const Row& row, Columns<Row> columns) {
  Json j = Json::object();
  for (const Column<Row>& c : columns) j[c.name] = CellJson(c.get(row));
  return j;
}

// "name1,name2,...\n".
template <typename Row>
std::string CsvHeader(Columns<Row> columns) {
  std::string out;
  for (const Column<Row>& c : columns) {
    if (!out.empty()) out += ',';
    out += c.name;
  }
  return out + "\n";
}

// Appends "v1,v2,...\n".
template <typename Row>
void AppendCsvRow(const Row& row, Columns<Row> columns, std::string* out) {
  bool first = true;
  for (const Column<Row>& c : columns) {
    if (!first) *out += ',';
    first = false;
    AppendCsvCell(c.get(row), out);
  }
  *out += '\n';
}

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_RECORD_CODEC_H_
