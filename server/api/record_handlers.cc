// The records of a study: /iterations and /crashes, as JSON pages with a
// keyset cursor or as one streamed CSV. Both forms come from the record
// codec's column tables.
#include <cmath>
#include <memory>
#include <set>
#include <string_view>

#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "api/record_codec.h"

namespace platoonlab::api {
namespace {

constexpr int kCsvPage = 2000;  // rows read per transaction while streaming

// The columns of a study's records: the codec's, and for a sweep study one
// "sweep.<key>" column per swept parameter right after "mpr".
template <typename Row>
using ColumnList = std::shared_ptr<const std::vector<Column<Row>>>;

// What the sweep columns read: the plan and the columns' names.
struct SweepColumnsState {
  study::StudyPlan plan;
  std::vector<std::string> names;  // "sweep.<key>"
};

template <typename Row>
ColumnList<Row> StudyColumns(Columns<Row> base, const study::StudyPlan& plan) {
  auto out = std::make_shared<std::vector<Column<Row>>>();
  auto state = std::make_shared<SweepColumnsState>();
  state->plan = plan;
  for (const study::SweepAxis& a : plan.sweep)
    state->names.push_back(kSweepQueryPrefix + a.key);
  for (const Column<Row>& c : base) {
    out->push_back(c);
    if (std::string_view(c.name) != "mpr") continue;
    for (size_t k = 0; k < plan.sweep.size(); ++k) {
      // An integer parameter's values as integers (study/sweep.h).
      const bool integer = study::SweepKeyIsInteger(plan.sweep[k].key);
      out->push_back(
          {state->names[k].c_str(), [state, k, integer](const Row& r) {
             const double v =
                 state->plan.sweep_values_at(r.mpr_index)[k].second;
             return integer ? Cell(static_cast<int64_t>(std::llround(v)))
                            : Cell(v);
           }});
    }
  }
  return out;
}

// Reads up to filter.limit rows after the filter's cursor, in key order
// (StudyStore::ListIterations or ListCrashes).
template <typename Row>
using PageReader = Status (store::StudyStore::*)(int64_t study_id,
                                                 const store::RecordFilter&,
                                                 std::vector<Row>*);

// The whole list (up to `limit` rows) as CSV, read page by page.
template <typename Row>
ApiResponse CsvList(store::ReadPool* reads, int64_t study_id,
                    store::RecordFilter f, int64_t limit, const char* what,
                    PageReader<Row> read, ColumnList<Row> column_list) {
  ApiResponse r;
  r.content_type = "text/csv; charset=utf-8";
  r.SetHeader("Content-Disposition", "attachment; filename=\"study-" +
                                         std::to_string(study_id) + "-" + what +
                                         ".csv\"");
  r.stream = [reads, f, limit, study_id, read,
              column_list](const ChunkSink& sink) mutable {
    const Columns<Row> columns(*column_list);
    if (!sink(CsvHeader(columns))) return false;
    int64_t left = limit;
    while (left > 0) {
      f.limit = static_cast<int>(std::min<int64_t>(kCsvPage, left));
      std::vector<Row> rows;
      Status s = reads->With([&](store::StudyStore& st) {
        return (st.*read)(study_id, f, &rows);
      });
      if (!s.ok()) return false;
      std::string out;
      for (const Row& row : rows) AppendCsvRow(row, columns, &out);
      if (!rows.empty()) AdvanceCursor(rows.back(), &f);
      if (!out.empty() && !sink(out)) return false;
      left -= static_cast<int64_t>(rows.size());
      if (rows.size() < static_cast<size_t>(f.limit)) break;
    }
    return true;
  };
  return r;
}

// One JSON page: {"<what>": [...], "next": link or null}.
template <typename Row>
ApiResponse JsonPage(store::ReadPool* reads, const ApiRequest& req,
                     int64_t study_id, store::RecordFilter f, int64_t limit,
                     const char* what, PageReader<Row> read,
                     ColumnList<Row> column_list) {
  const Columns<Row> columns(*column_list);
  f.limit = static_cast<int>(limit) + 1;  // one more: is there a next page?
  std::vector<Row> rows;
  Status s = reads->With(
      [&](store::StudyStore& st) { return (st.*read)(study_id, f, &rows); });
  if (!s.ok()) return StatusProblem(s);
  Json list = Json::array();
  for (size_t i = 0; i < rows.size() && i < static_cast<size_t>(limit); ++i)
    list.push_back(RowJson(rows[i], columns));
  Json next = nullptr;
  if (rows.size() > static_cast<size_t>(limit)) {
    std::vector<std::pair<std::string, std::string>> q = {
        {"algorithm", req.Query("algorithm").value_or("")},
        {"mpr", req.Query("mpr").value_or("")}};
    for (const std::string& name : SweepQueryNames(req))
      q.emplace_back(name, req.Query(name).value_or(""));
    q.emplace_back("limit", std::to_string(limit));
    q.emplace_back("cursor", CursorOf(rows[limit - 1]));
    next = Link("/api/v1/studies/" + std::to_string(study_id) + "/" + what, q);
  }
  return JsonResponse(200, {{what, list}, {"next", next}});
}

}  // namespace

ApiResponse Handlers::Iterations(ApiRequest& req) {
  return Records(req, false);
}
ApiResponse Handlers::Crashes(ApiRequest& req) { return Records(req, true); }

ApiResponse Handlers::Records(ApiRequest& req, bool crashes) {
  std::set<std::string> allowed = {"algorithm", "mpr", "limit", "cursor",
                                   "format"};
  allowed.merge(SweepQueryNames(req));  // checked against the study below
  if (auto bad = CheckQuery(req, allowed)) return *bad;
  study::StudyRow row;
  study::StudyPlan plan;
  if (auto err = LoadStudyPlan(reads_, req, &row, &plan)) return *err;
  std::vector<FieldError> errors;
  store::RecordFilter f;
  if (auto a = req.Query("algorithm")) {
    simcore::Algorithm alg;
    if (FindAlgorithm(plan, *a, &alg, &errors))
      f.algorithm = simcore::AlgorithmName(alg);
  }
  std::vector<int> grid;
  bool filtered = false;
  if (FindGridPoints(plan, req, &grid, &filtered, &errors) && filtered) {
    if (grid.size() == 1) {
      f.mpr_index = grid[0];
    } else {
      f.mpr_indices = grid;
    }
  }
  const std::string format = req.Query("format").value_or("json");
  if (format != "json" && format != "csv") {
    errors.push_back({"format", Quote(format) + " is not json or csv"});
  }
  const bool csv = format == "csv";
  int64_t limit = 0;
  QueryInt(req, "limit", 1, csv ? INT64_MAX : kMaxRecordPage,
           csv ? INT64_MAX : kDefaultRecordPage, &limit, &errors);
  if (auto c = req.Query("cursor")) ParseCursor(*c, crashes, &f, &errors);
  if (!errors.empty()) return ValidationProblem(errors);

  if (crashes) {
    return csv ? CsvList(reads_, row.id, f, limit, "crashes",
                         &store::StudyStore::ListCrashes,
                         StudyColumns(CrashRowColumns(), plan))
               : JsonPage(reads_, req, row.id, f, limit, "crashes",
                          &store::StudyStore::ListCrashes,
                          StudyColumns(CrashRowColumns(), plan));
  }
  return csv ? CsvList(reads_, row.id, f, limit, "iterations",
                       &store::StudyStore::ListIterations,
                       StudyColumns(IterationColumns(), plan))
             : JsonPage(reads_, req, row.id, f, limit, "iterations",
                        &store::StudyStore::ListIterations,
                        StudyColumns(IterationColumns(), plan));
}

}  // namespace platoonlab::api
