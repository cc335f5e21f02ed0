#include "study/config_json.h"

#include "simcore/param_registry.h"

namespace platoonlab::study {

using simcore::ParamInfo;
using simcore::ParamKind;

Json ConfigToJson(const simcore::Params& params) {
  Json config = Json::object();
  for (const ParamInfo& info : simcore::ParamRegistry()) {
    const double v = info.get(params);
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
    }
  }
  return config;
}

simcore::Status ApplyParamsJson(const nlohmann::json& overrides,
                                const std::string& field_prefix,
                                simcore::Params* params) {
  const std::string prefix = field_prefix.empty() ? "" : field_prefix + ".";
  if (!overrides.is_object()) {
    return simcore::Status::InvalidArgument(
        field_prefix, "must be an object of {\"key\": value}");
  }
  for (const auto& [key, value] : overrides.items()) {
    const ParamInfo* info = simcore::FindParam(key);
    if (!info) {
      return simcore::Status::InvalidArgument(
          prefix + key,
          "unknown parameter (GET /api/v1/algorithms lists them)");
    }
    simcore::Status s;
    if (info->kind == ParamKind::kChoice) {
      if (!value.is_string()) {
        return simcore::Status::InvalidArgument(
            prefix + key,
            value.dump() + " is not a string; expected " + info->RangeText());
      }
      s = simcore::SetParamChoice(*params, *info, value.get<std::string>());
    } else {
      if (!value.is_number()) {
        return simcore::Status::InvalidArgument(
            prefix + key,
            value.dump() + " is not a number; expected " + info->RangeText());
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
  return ApplyParamsJson(stored, field_prefix, params);
}

}  // namespace platoonlab::study
