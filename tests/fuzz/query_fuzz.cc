// Query-string reading (api/query): strict parameter lists, integers in a
// range, MPR and algorithm names of a study, and the keyset cursors of
// /iterations and /crashes. The input is read as a query string
// ("k=v&k=v...", the split cpp-httplib makes). Besides not crashing: an
// accepted integer is in its range, an accepted cursor written back by
// CursorOf reads back to the same key, and Link writes a client's values as
// URL-safe bytes only.
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "api/query.h"
#include "fuzz_check.h"

using namespace platoonlab;

namespace {

void CheckCursor(const std::string& text, bool crashes) {
  store::RecordFilter f;
  std::vector<api::FieldError> errors;
  if (!api::ParseCursor(text, crashes, &f, &errors)) {
    FUZZ_CHECK(errors.size() == 1 && errors[0].field == "cursor");
    return;
  }
  FUZZ_CHECK(errors.empty());
  FUZZ_CHECK(f.after_mpr_index >= 0 && f.after_iteration >= 0);
  // The cursor of the row at that key is a cursor for the same key.
  std::string again;
  if (crashes) {
    store::CrashRow row;
    row.algorithm = f.after_algorithm;
    row.mpr_index = f.after_mpr_index;
    row.iteration = f.after_iteration;
    row.crash.car = f.after_car;
    again = api::CursorOf(row);
  } else {
    store::IterationRow row;
    row.algorithm = f.after_algorithm;
    row.mpr_index = f.after_mpr_index;
    row.record.iteration = static_cast<uint64_t>(f.after_iteration);
    again = api::CursorOf(row);
  }
  store::RecordFilter g;
  FUZZ_CHECK(api::ParseCursor(again, crashes, &g, &errors));
  FUZZ_CHECK(g.after_algorithm == f.after_algorithm &&
             g.after_mpr_index == f.after_mpr_index &&
             g.after_iteration == f.after_iteration &&
             g.after_car == f.after_car);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  api::ApiRequest req;
  req.method = "GET";
  req.path = "/api/v1/studies/1/crashes";
  req.path_params = {"1"};
  std::vector<std::pair<std::string, std::string>> pairs;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find('&', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    const size_t eq = item.find('=');
    std::string k = item.substr(0, eq);
    std::string v = eq == std::string::npos ? "" : item.substr(eq + 1);
    req.query.emplace(k, v);
    // Link's names are the handler's own; the values come from the client.
    pairs.emplace_back("cursor", std::move(v));
    start = end + 1;
  }

  std::optional<api::ApiResponse> bad = api::CheckQuery(
      req, {"algorithm", "mpr", "limit", "cursor", "format", "iteration"});
  if (bad) FUZZ_CHECK(bad->status == 400);

  std::vector<api::FieldError> errors;
  int64_t limit = 0;
  if (api::QueryInt(req, "limit", 1, 1000, 100, &limit, &errors)) {
    FUZZ_CHECK(limit >= 1 && limit <= 1000);
  } else {
    FUZZ_CHECK(!errors.empty() && errors.back().field == "limit");
  }

  study::StudyPlan plan;
  plan.algorithms = {simcore::Algorithm::kSD, simcore::Algorithm::kTKED};
  plan.mprs = {0.0, 0.1, 0.25, 1.0};
  for (const auto& [k, v] : req.query) {
    if (k == "cursor") {
      CheckCursor(v, false);
      CheckCursor(v, true);
    } else if (k == "mpr") {
      int index = -1;
      if (api::FindMpr(plan, v, &index, &errors)) {
        FUZZ_CHECK(index >= 0 && index < static_cast<int>(plan.mprs.size()));
      }
    } else if (k == "algorithm") {
      simcore::Algorithm a;
      if (api::FindAlgorithm(plan, v, &a, &errors)) {
        FUZZ_CHECK(std::string(simcore::AlgorithmName(a)) == v);
      }
    }
  }
  // Error messages quote a value by a short excerpt only.
  for (const api::FieldError& e : errors) FUZZ_CHECK(e.message.size() < 400);

  const std::string link = api::Link(req.path, pairs);
  FUZZ_CHECK(link.rfind(req.path, 0) == 0);
  for (size_t i = req.path.size(); i < link.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(link[i]);
    FUZZ_CHECK(c > 0x20 && c < 0x7f);
  }
  return 0;
}
