// The records of a study: /iterations and /crashes, as JSON pages with a
// keyset cursor or as one streamed CSV. Both forms come from the record
// codec's column tables.
#include "api/handlers.h"
#include "api/json_response.h"
#include "api/query.h"
#include "api/record_codec.h"

namespace platoonlab::api {
namespace {

constexpr int kCsvPage = 2000;  // rows read per transaction while streaming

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
                    PageReader<Row> read, Columns<Row> columns) {
  ApiResponse r;
  r.content_type = "text/csv; charset=utf-8";
  r.SetHeader("Content-Disposition", "attachment; filename=\"study-" +
                                         std::to_string(study_id) + "-" + what +
                                         ".csv\"");
  r.stream = [reads, f, limit, study_id, read,
              columns](const ChunkSink& sink) mutable {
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
                     Columns<Row> columns) {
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
    next = Link("/api/v1/studies/" + std::to_string(study_id) + "/" + what,
                {{"algorithm", req.Query("algorithm").value_or("")},
                 {"mpr", req.Query("mpr").value_or("")},
                 {"limit", std::to_string(limit)},
                 {"cursor", CursorOf(rows[limit - 1])}});
  }
  return JsonResponse(200, {{what, list}, {"next", next}});
}

}  // namespace

ApiResponse Handlers::Iterations(ApiRequest& req) {
  return Records(req, false);
}
ApiResponse Handlers::Crashes(ApiRequest& req) { return Records(req, true); }

ApiResponse Handlers::Records(ApiRequest& req, bool crashes) {
  if (auto bad =
          CheckQuery(req, {"algorithm", "mpr", "limit", "cursor", "format"}))
    return *bad;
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
  if (auto m = req.Query("mpr")) {
    int index = 0;
    if (FindMpr(plan, *m, &index, &errors)) f.mpr_index = index;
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
                         &store::StudyStore::ListCrashes, CrashRowColumns())
               : JsonPage(reads_, req, row.id, f, limit, "crashes",
                          &store::StudyStore::ListCrashes, CrashRowColumns());
  }
  return csv ? CsvList(reads_, row.id, f, limit, "iterations",
                       &store::StudyStore::ListIterations, IterationColumns())
             : JsonPage(reads_, req, row.id, f, limit, "iterations",
                        &store::StudyStore::ListIterations, IterationColumns());
}

}  // namespace platoonlab::api
