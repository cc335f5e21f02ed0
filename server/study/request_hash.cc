#include "study/request_hash.h"

#include "study/config_json.h"
#include "study/sha256.h"

namespace platoonlab::study {

std::string RequestHash(const StudySpec& spec) {
  Json j = Json::object();
  j["name"] = spec.name;
  Json algs = Json::array();
  for (auto a : spec.algorithms) algs.push_back(simcore::AlgorithmName(a));
  j["algorithms"] = algs;
  j["mpr"] = spec.mprs;
  j["iterations"] = spec.iterations;
  j["seed"] = spec.seed;
  j["config"] = ConfigToJson(spec.params);
  // Only with a sweep, so that a study without one hashes as before.
  if (!spec.sweep.empty())
    j["sweep"] = Json::parse(SweepToJsonText(spec.sweep));
  return Sha256Hex(j.dump());
}

}  // namespace platoonlab::study
