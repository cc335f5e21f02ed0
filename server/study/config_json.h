// A study's parameters as JSON: the resolved configuration (every parameter,
// the form stored with a study and written in every summary) and overrides
// ({"key": value}) read from a request or a stored study.
#ifndef PLATOONLAB_STUDY_CONFIG_JSON_H_
#define PLATOONLAB_STUDY_CONFIG_JSON_H_

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "simcore/params.h"
#include "simcore/status.h"
#include "study/sweep.h"

namespace platoonlab::study {

// Key order is kept: documents are written in the order they are built.
using Json = nlohmann::ordered_json;

// {"platoon.n_vehicles": 11, ..., "hv.reaction": "onset"}: every parameter
// (a key at its default left out where the registry says so), and the lead's
// profile under "lead_profile" when there is one.
Json ConfigToJson(const simcore::Params& params);

// The key of the lead's profile in a study request and a stored
// configuration: {"t_s": [...], "a_mps2": [...]} (docs/model.md section 11.4).
inline constexpr const char* kLeadProfileKey = "lead_profile";
Json LeadProfileToJson(const simcore::LeadParams& lead);
// Reads a lead profile into params->lead; errors name `field`(.t_s|.a_mps2),
// the value and the limit (simcore::CheckLeadProfile).
simcore::Status ApplyLeadProfileJson(const nlohmann::json& value,
                                     const std::string& field,
                                     simcore::Params* params);
// How ApplyParamsJson treats values outside today's ranges.
enum class ParamRanges {
  kCheck,  // a request: each value within the registry's range
  // A stored study: each value as it was accepted, whatever today's ranges
  // (they may have been tightened since); keys and types are still checked.
  kAsStored,
};

// Applies {"key": value} overrides (numbers, or names for choice parameters).
// Errors name "<field_prefix>.<key>", the value and the valid range.
simcore::Status ApplyParamsJson(const nlohmann::json& overrides,
                                const std::string& field_prefix,
                                simcore::Params* params,
                                ParamRanges ranges = ParamRanges::kCheck);

// Deepest nesting of arrays and objects accepted in a request body [-].
inline constexpr int kMaxJsonDepth = 64;
// Scans the bytes of a JSON text (strings skipped) for nesting deeper than
// `max_depth`, before any parser or walker recurses on it. Errors name
// `field` and the byte offset.
simcore::Status CheckJsonDepth(std::string_view text, int max_depth,
                               const std::string& field);

// A short, flat excerpt of a value for an error message: scalars as JSON
// (strings cut to 40 bytes), containers by kind and size ("an object of 3
// fields"); never walks into a container.
std::string FlatExcerpt(const nlohmann::json& value);

// A stored study's configuration (its resolved parameters as stored): keys
// the configuration lacks take the value they had when it was stored
// (simcore::LegacyParams), not today's default, so that a study resumes under
// the reading it was submitted with; then the stored values apply, without
// today's range checks (ParamRanges::kAsStored).
simcore::Status ApplyStoredConfig(const nlohmann::json& stored,
                                  const std::string& field_prefix,
                                  simcore::Params* params);

// One sweep value as JSON: an integer parameter's as an integer
// (SweepKeyIsInteger), a real one's as a number.
Json SweepValueJson(std::string_view key, double value);

// A study's sweep as stored and served: [{"key": K, "values": [...]}, ...];
// "" for no sweep (the text of a study from before sweeps).
std::string SweepToJsonText(const std::vector<SweepAxis>& sweep);
Json SweepToJson(const std::vector<SweepAxis>& sweep);
// The stored text back (no range checks: as accepted).
simcore::Status SweepFromJsonText(const std::string& text,
                                  std::vector<SweepAxis>* out);
// A request's "sweep": [{key, from, to, step} | {key, values}], at most
// kMaxSweeps; shape errors name sweep[i].field. CheckSweep is the caller's.
simcore::Status SweepFromRequestJson(const nlohmann::json& j,
                                     std::vector<SweepAxis>* out);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_CONFIG_JSON_H_
