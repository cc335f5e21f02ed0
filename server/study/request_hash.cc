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
  return Sha256Hex(j.dump());
}

}  // namespace platoonlab::study
