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

// kList: a list of numbers given as text ("2,5,9"); its numeric value (get)
// is the number of elements, its content is read and written as text.
enum class ParamKind { kReal, kInteger, kChoice, kList };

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
  // kList: the list as text ("2,5,9", "" when empty), its parser (checks each
  // element; the relations to other fields are ValidateParams'), and what an
  // element is ("car numbers 2..n").
  std::string (*get_text)(const Params&) = nullptr;
  Status (*set_text)(Params&, std::string_view) = nullptr;
  std::string list_format = {};

  double DefaultValue() const { return get(Params{}); }
  // "[0, 10]", "(0, 1]", "one of onset, delayed", a list's format.
  std::string RangeText() const;
  // 1.5, 11, "onset" (a list: its number of elements).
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

// Sets `key` from text ("1.5", "onset", "2,5,9"): unknown key, unparsable text
// and values outside the range are errors naming the key, the value and the
// valid range.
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
// The scenario keys' relations alone (docs/model.md section 11; part of
// ValidateParams): icv.positions inside the platoon, the fleet's shares, the
// V2V latency's bounds, the lead's profile.
Status ValidateScenario(const Params& params);
// A lead profile: as many times as accelerations, at most
// kMaxLeadProfilePoints, times increasing in [0, 3600] s, accelerations in
// [-20, 10] m/s^2. Errors name lead_profile(.t_s|.a_mps2) and the point.
Status CheckLeadProfile(const std::vector<double>& t_s,
                        const std::vector<double>& a_mps2);

}  // namespace simcore

#endif  // SIMCORE_PARAM_REGISTRY_H_
