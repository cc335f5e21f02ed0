// JSON of the resolved configuration and of the summary document
// ("platoonlab.summary/1", docs/summary.md). The CLI's --json and the server's
// /summary both come from here, so they compare byte for byte.
#ifndef PLATOONLAB_API_SUMMARY_JSON_H_
#define PLATOONLAB_API_SUMMARY_JSON_H_

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/stats.h"
#include "simcore/status.h"
#include "simcore/types.h"

namespace platoonlab::api {

using Json = nlohmann::ordered_json;

inline constexpr const char* kSummarySchema = "platoonlab.summary/1";

// {"platoon.n_vehicles": 11, ..., "hv.reaction": "onset"}: every parameter.
Json ConfigToJson(const simcore::Params& params);
// Applies {"key": value} overrides (numbers, or names for choice parameters).
// Errors name "<field_prefix>.<key>", the value and the valid range.
simcore::Status ApplyParamsJson(const nlohmann::json& overrides, const std::string& field_prefix,
                                simcore::Params* params);

Json PointToJson(const simcore::SummaryPoint& point);
Json SummaryToJson(int64_t seed, const simcore::Params& params,
                   const std::vector<simcore::SummaryPoint>& points, bool partial);
// The document as served and written: 2-space indent, trailing newline.
std::string SummaryText(int64_t seed, const simcore::Params& params,
                        const std::vector<simcore::SummaryPoint>& points, bool partial);

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_SUMMARY_JSON_H_
