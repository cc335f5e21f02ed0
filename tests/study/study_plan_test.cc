// A stored study resumes under the configuration it was stored with: keys
// added since (simcore::LegacyParams) take the value of the reading before
// they existed, not today's default.
#include "study/study_plan.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "simcore/param_registry.h"
#include "study/config_json.h"
#include "study/study_row.h"

namespace platoonlab::study {
namespace {

StudyRow RowWithConfig(const Json& config) {
  StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kTKED};
  spec.mprs = {0.8};
  spec.iterations = 8;
  StudyRow row = NewStudyRow(spec, "alice", "2026-12-01T00:00:00Z");
  row.config_json = config.dump();
  return row;
}

TEST(StoredConfigTest, KeysAbsentFromAStoredConfigTakeTheirLegacyValues) {
  // A configuration as stored before the readings were parameters: every key
  // of today's registry but the new ones.
  Json old = ConfigToJson(simcore::Params{});
  for (const simcore::LegacyParam& legacy : simcore::LegacyParams())
    old.erase(std::string(legacy.key));
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(RowWithConfig(old), &plan).ok());
  EXPECT_EQ(plan.params.hv.brake_lights, simcore::BrakeLights::kActual);
  EXPECT_EQ(plan.params.tked.hv_prediction,
            simcore::TkedHvPrediction::kOpenLoop);
  EXPECT_EQ(plan.params.hv.looming_threshold_radps, 0.0);
  // ... and its summary's config says so.
  const Json resolved = ConfigToJson(plan.params);
  EXPECT_EQ(resolved["hv.brake_lights"], "actual");
  EXPECT_EQ(resolved["tked.hv_prediction"], "open_loop");
}

TEST(StoredConfigTest, KeysPresentInAStoredConfigKeepTheirValues) {
  Json config = ConfigToJson(simcore::Params{});
  config["hv.brake_lights"] = "commanded";
  config["tked.hv_prediction"] = "hv_model";
  config["hv.looming_threshold_radps"] = 0.002;
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(RowWithConfig(config), &plan).ok());
  EXPECT_EQ(plan.params.hv.brake_lights, simcore::BrakeLights::kCommanded);
  EXPECT_EQ(plan.params.tked.hv_prediction,
            simcore::TkedHvPrediction::kHvModel);
  EXPECT_EQ(plan.params.hv.looming_threshold_radps, 0.002);
  // A new study's resolved configuration carries every key, so it never
  // falls back to a legacy value.
  for (const simcore::LegacyParam& legacy : simcore::LegacyParams())
    EXPECT_TRUE(ConfigToJson(simcore::Params{}).contains(legacy.key));
}

TEST(StoredConfigTest, AStudyStoredBeforeNewtonResumesOnLbfgs) {
  // The configuration exactly as stored while lbfgs was the default: the
  // default changed, the stored study's solver did not.
  std::ifstream in(STORED_CONFIG_BEFORE_NEWTON);
  std::stringstream text;
  text << in.rdbuf();
  const Json stored = Json::parse(text.str());
  ASSERT_EQ(stored["tked.algorithm"], "lbfgs");
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(RowWithConfig(stored), &plan).ok());
  EXPECT_EQ(plan.params.tked.algorithm, simcore::TkedAlgorithm::kLbfgs);
  // Stored without the key (before it existed): lbfgs too.
  Json older = stored;
  older.erase("tked.algorithm");
  ASSERT_TRUE(PlanFromRow(RowWithConfig(older), &plan).ok());
  EXPECT_EQ(plan.params.tked.algorithm, simcore::TkedAlgorithm::kLbfgs);
  // A study created with newton stores newton, and resumes on it.
  simcore::Params with_newton;
  with_newton.tked.algorithm = simcore::TkedAlgorithm::kNewton;
  const Json fresh = ConfigToJson(with_newton);
  EXPECT_EQ(fresh["tked.algorithm"], "newton");
  ASSERT_TRUE(PlanFromRow(RowWithConfig(fresh), &plan).ok());
  EXPECT_EQ(plan.params.tked.algorithm, simcore::TkedAlgorithm::kNewton);
}

// hv.model, the driver seam, is left out of a configuration while it names
// the model from before the seam (paper), so that summaries and request
// hashes read as they did; a stored configuration without it runs that model,
// and one that names it keeps it.
TEST(StoredConfigTest, TheDriverSeamIsOmittedAtItsDefault) {
  const Json config = ConfigToJson(simcore::Params{});
  EXPECT_FALSE(config.contains("hv.model"));
  for (const simcore::ParamInfo& p : simcore::ParamRegistry())
    EXPECT_EQ(config.contains(p.key), !p.omitted_at_default) << p.key;
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(RowWithConfig(config), &plan).ok());
  EXPECT_EQ(plan.params.hv.model, simcore::HvModel::kPaper);
  Json named = config;
  named["hv.model"] = "paper";
  ASSERT_TRUE(PlanFromRow(RowWithConfig(named), &plan).ok());
  EXPECT_EQ(plan.params.hv.model, simcore::HvModel::kPaper);
  named["hv.model"] = "idm";
  ASSERT_TRUE(PlanFromRow(RowWithConfig(named), &plan).ok());
  EXPECT_EQ(plan.params.hv.model, simcore::HvModel::kIdm);
  named["hv.model"] = "krauss";  // not a driver model of the catalogue
  EXPECT_FALSE(PlanFromRow(RowWithConfig(named), &plan).ok());
}

// newton is the default of a new study that runs TKED; a study without TKED
// keeps lbfgs (study::StudyDefaults), so that its configuration, and with it
// its summary and request hash, is byte for byte the one stored while lbfgs
// was the default.
TEST(StudyDefaultsTest, NewtonForTkedLbfgsKeptByAStudyWithoutIt) {
  EXPECT_EQ(simcore::Params{}.tked.algorithm, simcore::TkedAlgorithm::kNewton);
  using simcore::Algorithm;
  EXPECT_EQ(StudyDefaults({Algorithm::kTKED}).tked.algorithm,
            simcore::TkedAlgorithm::kNewton);
  EXPECT_EQ(StudyDefaults({Algorithm::kSD, Algorithm::kTKED}).tked.algorithm,
            simcore::TkedAlgorithm::kNewton);
  std::ifstream in(STORED_CONFIG_BEFORE_NEWTON);
  std::stringstream text;
  text << in.rdbuf();
  const std::string before = Json::parse(text.str()).dump();
  for (const std::vector<Algorithm>& algorithms :
       std::vector<std::vector<Algorithm>>{
           {Algorithm::kSD},
           {Algorithm::kSD, Algorithm::kDB, Algorithm::kSMC},
           {Algorithm::kACC, Algorithm::kCaccPloeg}}) {
    const simcore::Params p = StudyDefaults(algorithms);
    EXPECT_EQ(p.tked.algorithm, simcore::TkedAlgorithm::kLbfgs);
    EXPECT_EQ(ConfigToJson(p).dump(), before);
  }
  // Everything but the solver is today's default.
  simcore::Params tked = StudyDefaults({Algorithm::kTKED});
  tked.tked.algorithm = simcore::TkedAlgorithm::kLbfgs;
  EXPECT_EQ(ConfigToJson(tked).dump(), before);
}

}  // namespace
}  // namespace platoonlab::study
