// A study's parameters as JSON: the resolved configuration (every parameter,
// the form stored with a study and written in every summary) and overrides
// ({"key": value}) read from a request or a stored study.
#ifndef PLATOONLAB_STUDY_CONFIG_JSON_H_
#define PLATOONLAB_STUDY_CONFIG_JSON_H_

#include <nlohmann/json.hpp>
#include <string>

#include "simcore/params.h"
#include "simcore/status.h"

namespace platoonlab::study {

// Key order is kept: documents are written in the order they are built.
using Json = nlohmann::ordered_json;

// {"platoon.n_vehicles": 11, ..., "hv.reaction": "onset"}: every parameter.
Json ConfigToJson(const simcore::Params& params);
// Applies {"key": value} overrides (numbers, or names for choice parameters).
// Errors name "<field_prefix>.<key>", the value and the valid range.
simcore::Status ApplyParamsJson(const nlohmann::json& overrides,
                                const std::string& field_prefix,
                                simcore::Params* params);

// A stored study's configuration (its resolved parameters as stored): keys
// the configuration lacks take the value they had when it was stored
// (simcore::LegacyParams), not today's default, so that a study resumes under
// the reading it was submitted with; then the stored values apply.
simcore::Status ApplyStoredConfig(const nlohmann::json& stored,
                                  const std::string& field_prefix,
                                  simcore::Params* params);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CONFIG_JSON_H_
