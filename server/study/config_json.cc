#include "study/config_json.h"

#include <cmath>

#include "simcore/param_registry.h"

namespace platoonlab::study {

using simcore::ParamInfo;
using simcore::ParamKind;

Json ConfigToJson(const simcore::Params& params) {
  Json config = Json::object();
  for (const ParamInfo& info : simcore::ParamRegistry()) {
    const double v = info.get(params);
    if (info.omitted_at_default && v == info.DefaultValue()) continue;
    switch (info.kind) {
      case ParamKind::kChoice:
        config[info.key] = info.FormatValue(v);
        break;
      case ParamKind::kInteger:
        config[info.key] = static_cast<int64_t>(v);
        break;
      case ParamKind::kReal:
        config[info.key] = v;
        break;
      case ParamKind::kList:
        config[info.key] = info.get_text(params);
        break;
    }
  }
  // The lead's profile (lead.manoeuvre = profile), stored with the study so
  // that it resumes; absent otherwise.
  if (!params.lead.profile_t_s.empty()) {
    config[kLeadProfileKey] = LeadProfileToJson(params.lead);
  }
  return config;
}

Json LeadProfileToJson(const simcore::LeadParams& lead) {
  Json j = Json::object();
  j["t_s"] = lead.profile_t_s;
  j["a_mps2"] = lead.profile_a_mps2;
  return j;
}

simcore::Status ApplyLeadProfileJson(const nlohmann::json& value,
                                     const std::string& field,
                                     simcore::Params* params) {
  if (!value.is_object()) {
    return simcore::Status::InvalidArgument(
        field,
        FlatExcerpt(value) + " is not {\"t_s\": [...], \"a_mps2\": [...]}");
  }
  std::vector<double> columns[2];
  const char* names[2] = {"t_s", "a_mps2"};
  for (const auto& [key, v] : value.items()) {
    if (key != names[0] && key != names[1]) {
      return simcore::Status::InvalidArgument(
          field + "." + key.substr(0, 64) + (key.size() > 64 ? "..." : ""),
          "unknown field; valid: t_s, a_mps2");
    }
  }
  for (int c = 0; c < 2; ++c) {
    const std::string name = field + "." + names[c];
    if (!value.contains(names[c])) {
      return simcore::Status::InvalidArgument(
          name, "is required (a list of numbers)");
    }
    const nlohmann::json& list = value[names[c]];
    if (!list.is_array() || list.empty()) {
      return simcore::Status::InvalidArgument(
          name, FlatExcerpt(list) + " is not a non-empty list of numbers");
    }
    if (list.size() > static_cast<size_t>(simcore::kMaxLeadProfilePoints)) {
      return simcore::Status::InvalidArgument(
          name, std::to_string(list.size()) + " points; at most " +
                    std::to_string(simcore::kMaxLeadProfilePoints));
    }
    for (const nlohmann::json& x : list) {
      if (!x.is_number()) {
        return simcore::Status::InvalidArgument(
            name, FlatExcerpt(x) + " is not a number");
      }
      columns[c].push_back(x.get<double>());
    }
  }
  simcore::Status s = simcore::CheckLeadProfile(columns[0], columns[1]);
  if (!s.ok()) {
    // Its fields are named lead_profile(.t_s|.a_mps2): under `field` here.
    std::string sub = s.field().substr(std::string(kLeadProfileKey).size());
    return simcore::Status::InvalidArgument(field + sub, s.message());
  }
  params->lead.profile_t_s = std::move(columns[0]);
  params->lead.profile_a_mps2 = std::move(columns[1]);
  return simcore::Status::Ok();
}

std::string FlatExcerpt(const nlohmann::json& value) {
  if (value.is_object()) {
    return "an object of " + std::to_string(value.size()) + " field" +
           (value.size() == 1 ? "" : "s");
  }
  if (value.is_array()) {
    return "an array of " + std::to_string(value.size()) + " element" +
           (value.size() == 1 ? "" : "s");
  }
  if (value.is_string()) {
    const std::string& text = value.get_ref<const std::string&>();
    if (text.size() <= 40) {
      return nlohmann::json(text).dump(
          -1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
    return nlohmann::json(text.substr(0, 37))
        .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
        .insert(38, "...");
  }
  // A number, a boolean or null: one token.
  return value.dump();
}

simcore::Status CheckJsonDepth(std::string_view text, int max_depth,
                               const std::string& field) {
  int depth = 0;
  bool in_string = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character, whatever it is
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) {
        return simcore::Status::InvalidArgument(
            field, "nests arrays and objects deeper than " +
                       std::to_string(max_depth) + " levels (at byte " +
                       std::to_string(i) + ")");
      }
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return simcore::Status::Ok();
}

simcore::Status ApplyParamsJson(const nlohmann::json& overrides,
                                const std::string& field_prefix,
                                simcore::Params* params, ParamRanges ranges) {
  const std::string prefix = field_prefix.empty() ? "" : field_prefix + ".";
  if (!overrides.is_object()) {
    return simcore::Status::InvalidArgument(
        field_prefix, "must be an object of {\"key\": value}");
  }
  for (const auto& [key, value] : overrides.items()) {
    if (key == kLeadProfileKey && ranges == ParamRanges::kAsStored) {
      simcore::Status s = ApplyLeadProfileJson(value, prefix + key, params);
      if (!s.ok()) return s;
      continue;
    }
    const ParamInfo* info = simcore::FindParam(key);
    if (!info) {
      // The client's name, cut short (a known one is short).
      return simcore::Status::InvalidArgument(
          prefix + key.substr(0, 64) + (key.size() > 64 ? "..." : ""),
          "unknown parameter (GET /api/v1/algorithms lists them)");
    }
    simcore::Status s;
    if (info->kind == ParamKind::kList) {
      // "2,5,9", or a list of numbers.
      std::string text;
      if (value.is_string()) {
        text = value.get<std::string>();
      } else if (value.is_array()) {
        for (const nlohmann::json& x : value) {
          if (!x.is_number()) {
            return simcore::Status::InvalidArgument(
                prefix + key, FlatExcerpt(x) + " is not a number; expected " +
                                  info->RangeText());
          }
          if (!text.empty()) text += ",";
          text += nlohmann::json(x).dump();
        }
      } else {
        return simcore::Status::InvalidArgument(
            prefix + key, FlatExcerpt(value) + " is not a list; expected " +
                              info->RangeText());
      }
      if (text.size() > 4096) {
        return simcore::Status::InvalidArgument(
            prefix + key, std::to_string(text.size()) +
                              " bytes; at most 4096 (" + info->RangeText() +
                              ")");
      }
      s = info->set_text(*params, text);
    } else if (info->kind == ParamKind::kChoice) {
      if (!value.is_string()) {
        return simcore::Status::InvalidArgument(
            prefix + key, FlatExcerpt(value) + " is not a string; expected " +
                              info->RangeText());
      }
      s = simcore::SetParamChoice(*params, *info, value.get<std::string>());
    } else {
      if (!value.is_number()) {
        return simcore::Status::InvalidArgument(
            prefix + key, FlatExcerpt(value) + " is not a number; expected " +
                              info->RangeText());
      }
      if (ranges == ParamRanges::kAsStored) {
        info->set(*params, value.get<double>());
        continue;
      }
      s = simcore::SetParamValue(*params, *info, value.get<double>());
    }
    if (!s.ok())
      return simcore::Status::InvalidArgument(prefix + key, s.message());
  }
  return simcore::Status::Ok();
}

simcore::Status ApplyStoredConfig(const nlohmann::json& stored,
                                  const std::string& field_prefix,
                                  simcore::Params* params) {
  if (stored.is_object()) {
    for (const simcore::LegacyParam& legacy : simcore::LegacyParams()) {
      if (stored.contains(std::string(legacy.key))) continue;
      const ParamInfo* info = simcore::FindParam(legacy.key);
      if (info) info->set(*params, legacy.value);
    }
  }
  return ApplyParamsJson(stored, field_prefix, params, ParamRanges::kAsStored);
}

Json SweepValueJson(std::string_view key, double value) {
  if (SweepKeyIsInteger(key) && std::isfinite(value))
    return Json(static_cast<int64_t>(std::llround(value)));
  return Json(value);
}

Json SweepToJson(const std::vector<SweepAxis>& sweep) {
  Json out = Json::array();
  for (const SweepAxis& a : sweep) {
    Json j = Json::object();
    j["key"] = a.key;
    Json values = Json::array();
    for (double v : a.values) values.push_back(SweepValueJson(a.key, v));
    j["values"] = std::move(values);
    if (a.one_at_a_time) j["one_at_a_time"] = true;
    out.push_back(std::move(j));
  }
  return out;
}

std::string SweepToJsonText(const std::vector<SweepAxis>& sweep) {
  return sweep.empty() ? std::string() : SweepToJson(sweep).dump();
}

simcore::Status SweepFromJsonText(const std::string& text,
                                  std::vector<SweepAxis>* out) {
  out->clear();
  try {
    for (const auto& j : nlohmann::json::parse(text)) {
      SweepAxis a;
      a.key = j.at("key").get<std::string>();
      a.values = j.at("values").get<std::vector<double>>();
      a.one_at_a_time = j.value("one_at_a_time", false);
      out->push_back(std::move(a));
    }
  } catch (const nlohmann::json::exception& e) {
    return simcore::Status::Corruption(
        "sweep", std::string("stored sweep is unreadable: ") + e.what());
  }
  return simcore::Status::Ok();
}

simcore::Status SweepFromRequestJson(const nlohmann::json& j,
                                     std::vector<SweepAxis>* out) {
  using simcore::Status;
  out->clear();
  if (!j.is_array()) {
    return Status::InvalidArgument(
        "sweep", "must be an array of {key, from, to, step} or {key, values}");
  }
  if (j.size() > kMaxSweeps) {
    return Status::InvalidArgument("sweep", std::to_string(j.size()) +
                                                " sweeps; at most " +
                                                std::to_string(kMaxSweeps));
  }
  for (size_t i = 0; i < j.size(); ++i) {
    const std::string f = "sweep[" + std::to_string(i) + "]";
    const nlohmann::json& e = j[i];
    if (!e.is_object()) {
      return Status::InvalidArgument(
          f, "must be {key, from, to, step} or {key, values}");
    }
    for (auto it = e.begin(); it != e.end(); ++it) {
      const std::string& k = it.key();
      if (k != "key" && k != "from" && k != "to" && k != "step" &&
          k != "values") {
        return Status::InvalidArgument(
            f + "." + k.substr(0, 40),
            "unknown field; expected key with from, to, step or values");
      }
    }
    if (!e.contains("key") || !e["key"].is_string()) {
      return Status::InvalidArgument(f + ".key",
                                     "is required: a parameter's key (string)");
    }
    const std::string key = e["key"].get<std::string>();
    SweepAxis a;
    if (e.contains("values")) {
      if (e.contains("from") || e.contains("to") || e.contains("step")) {
        return Status::InvalidArgument(
            f, "takes values or from, to, step, not both");
      }
      if (!e["values"].is_array()) {
        return Status::InvalidArgument(f + ".values",
                                       "must be an array of numbers");
      }
      if (e["values"].size() > kMaxSweepValues) {
        return Status::InvalidArgument(
            f + ".values", std::to_string(e["values"].size()) +
                               " values; at most " +
                               std::to_string(kMaxSweepValues) + " per sweep");
      }
      a.key = key;
      for (const auto& v : e["values"]) {
        if (!v.is_number()) {
          return Status::InvalidArgument(f + ".values",
                                         "must be an array of numbers");
        }
        a.values.push_back(v.get<double>());
      }
    } else {
      for (const char* part : {"from", "to", "step"}) {
        if (!e.contains(part) || !e[part].is_number()) {
          return Status::InvalidArgument(
              f + "." + part, "is required (a number) unless values is given");
        }
      }
      Status s = SweepRange(key, e["from"].get<double>(), e["to"].get<double>(),
                            e["step"].get<double>(), f, &a);
      if (!s.ok()) return s;
    }
    out->push_back(std::move(a));
  }
  return Status::Ok();
}

}  // namespace platoonlab::study
