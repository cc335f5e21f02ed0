// The POST /api/v1/studies body parser and validator (api/study_resource)
// and the CLI's list parsers (study/study_spec) on arbitrary bytes. Besides
// not crashing: an accepted request is a valid spec (every field in its range,
// the parameters pass ValidateParams, its config reads back to itself), and a
// refused one names a field and says why.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "api/study_resource.h"
#include "fuzz_check.h"
#include "simcore/param_registry.h"
#include "study/config_json.h"
#include "study/study_spec.h"

using namespace platoonlab;

namespace {

void CheckMprs(const std::vector<double>& mprs) {
  FUZZ_CHECK(!mprs.empty());
  FUZZ_CHECK(mprs.size() <= study::kMaxMprPoints);
  std::set<double> seen;
  for (double m : mprs) {
    FUZZ_CHECK(m >= 0.0 && m <= 1.0);
    FUZZ_CHECK(seen.insert(m).second);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);

  study::StudySpec spec;
  std::vector<api::FieldError> errors;
  api::ParseStudyRequest(text, &spec, &errors);
  for (const api::FieldError& e : errors) {
    FUZZ_CHECK(!e.field.empty());
    FUZZ_CHECK(e.field.size() <= 80);  // a client's names are cut short
    FUZZ_CHECK(!e.message.empty());
  }
  if (errors.empty()) {
    FUZZ_CHECK(!spec.algorithms.empty());
    std::set<simcore::Algorithm> algorithms(spec.algorithms.begin(),
                                            spec.algorithms.end());
    FUZZ_CHECK(algorithms.size() == spec.algorithms.size());
    CheckMprs(spec.mprs);
    FUZZ_CHECK(spec.iterations >= 1 &&
               spec.iterations <= study::kMaxIterationsPerPoint);
    FUZZ_CHECK(spec.seed >= 0);
    FUZZ_CHECK(spec.name.size() <= api::kMaxNameLength);
    FUZZ_CHECK(simcore::ValidateParams(spec.params).ok());
    FUZZ_CHECK(study::IterationsTotal(spec) ==
               static_cast<int64_t>(spec.algorithms.size() * spec.mprs.size()) *
                   spec.iterations);
    // The stored config is what the study runs with: it must read back.
    const study::Json config = study::ConfigToJson(spec.params);
    simcore::Params again;
    FUZZ_CHECK(study::ApplyParamsJson(nlohmann::json::parse(config.dump()),
                                      "params", &again)
                   .ok());
    FUZZ_CHECK(study::ConfigToJson(again) == config);
  }

  // The CLI's --mpr and --algorithms texts.
  std::vector<double> mprs;
  if (study::ParseMprText(text, "--mpr", &mprs).ok()) CheckMprs(mprs);
  std::vector<simcore::Algorithm> list;
  if (study::ParseAlgorithmList(text, "--algorithms", &list).ok()) {
    FUZZ_CHECK(!list.empty());
  }
  return 0;
}
