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

Json PointToJson(const simcore::SummaryPoint& point);
Json SummaryToJson(int64_t seed, const simcore::Params& params,
                   const std::vector<simcore::SummaryPoint>& points,
                   bool partial);
// The document as served and written: 2-space indent, trailing newline.
std::string SummaryText(int64_t seed, const simcore::Params& params,
                        const std::vector<simcore::SummaryPoint>& points,
                        bool partial);

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_SUMMARY_JSON_H_
