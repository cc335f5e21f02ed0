// JSON of the summary document
// ("platoonlab.summary/1", docs/summary.md). The CLI's --json and the server's
// /summary both come from here, so they compare byte for byte.
#ifndef PLATOONLAB_API_SUMMARY_JSON_H_
#define PLATOONLAB_API_SUMMARY_JSON_H_

#include <cstdint>
#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/stats.h"
#include "simcore/status.h"
#include "simcore/types.h"
#include "study/config_json.h"

namespace platoonlab::api {

using study::Json;

inline constexpr const char* kSummarySchema = "platoonlab.summary/1";
// summary/1 and, per point, the surrogate safety measures (docs/summary.md).
inline constexpr const char* kSummarySchema2 = "platoonlab.summary/2";
// The schema versions a client may ask for (?schema=, --json-schema).
inline constexpr int kSummarySchemaMin = 1;
inline constexpr int kSummarySchemaMax = 2;

// The values of the swept parameters at a point (study/sweep.h), (key,
// value) in the sweep's order; empty without a sweep.
using SweepValues = std::vector<std::pair<std::string, double>>;

// `schema` 2 adds the point's "ssm" object; `sweep`: the point's sweep
// values, written as "sweep": {key: value} after "mpr" when not empty.
Json PointToJson(const simcore::SummaryPoint& point, int schema = 1,
                 const SweepValues& sweep = {});
// The point's "ssm" object of summary/2.
Json SsmPointToJson(const simcore::SsmPointStats& ssm);
// `sweep`, when given, holds one entry per point (a sweep study's).
Json SummaryToJson(int64_t seed, const simcore::Params& params,
                   const std::vector<simcore::SummaryPoint>& points,
                   bool partial, int schema = 1,
                   const std::vector<SweepValues>* sweep = nullptr);
// The document as served and written: 2-space indent, trailing newline.
std::string SummaryText(int64_t seed, const simcore::Params& params,
                        const std::vector<simcore::SummaryPoint>& points,
                        bool partial, int schema = 1,
                        const std::vector<SweepValues>* sweep = nullptr);

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_SUMMARY_JSON_H_
