// The dotted keys of every model parameter ("hv.reaction_time_s.mean"), with
// unit, default, valid range and a one-line description; lookup, parsing and
// validation.
#ifndef SIMCORE_PARAM_REGISTRY_H_
#define SIMCORE_PARAM_REGISTRY_H_

#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"

namespace simcore {

enum class ParamKind { kReal, kInteger, kChoice };

struct ParamInfo {
  std::string key;          // dotted path, grouped by part of the model
  std::string unit;         // "m/s^2", "s", "-" ...
  std::string description;  // one line
  ParamKind kind = ParamKind::kReal;
  double min = 0.0;  // valid range [min, max] (exclusive where flagged)
  double max = 0.0;
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::vector<std::string> choices;  // kChoice: value is the index
  double (*get)(const Params&) = nullptr;
  void (*set)(Params&, double) = nullptr;
  // A seam's selector whose default is the model from before the seam
  // (hv.model = paper): left out of a configuration's JSON while at its
  // default, so that summaries and request hashes read as before it existed.
  bool omitted_at_default = false;

  double DefaultValue() const { return get(Params{}); }
  // "[0, 10]", "(0, 1]", "one of onset, delayed".
  std::string RangeText() const;
  // 1.5, 11, "onset".
  std::string FormatValue(double value) const;
};

// Every parameter, in a stable order (grouped by part of the model).
const std::vector<ParamInfo>& ParamRegistry();
// Keys added after studies were first stored, each with the value (a choice's
// index) under which a stored configuration that lacks the key was run: the
// reading before the key existed, which may differ from today's default.
struct LegacyParam {
  std::string_view key;
  double value;
};
std::span<const LegacyParam> LegacyParams();

// nullptr when the key is unknown.
const ParamInfo* FindParam(std::string_view key);

// Sets `key` from text ("1.5", "onset"): unknown key, unparsable text and
// values outside the range are errors naming the key, the value and the valid
// range.
Status SetParamFromText(Params& params, std::string_view key,
                        std::string_view text);
// Sets a numeric value (choice params take the choice's index) with a range
// check.
Status SetParamValue(Params& params, const ParamInfo& info, double value);
// Sets a choice parameter by name.
Status SetParamChoice(Params& params, const ParamInfo& info,
                      std::string_view name);

// Range checks of every field plus the relations between fields (min <= max of
// a clamp, dt < tau, ...). The first problem found is returned.
Status ValidateParams(const Params& params);

}  // namespace simcore

#endif  // SIMCORE_PARAM_REGISTRY_H_
