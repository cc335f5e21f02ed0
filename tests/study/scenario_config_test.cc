// The scenario keys in a stored configuration (docs/model.md section 11):
// absent at their defaults, so that stored studies keep their bytes, and a
// study's lead profile and list keys read back as they were stored.
#include <gtest/gtest.h>

#include "simcore/param_registry.h"
#include "study/config_json.h"
#include "study/study_plan.h"
#include "study/study_row.h"
#include "study/study_spec.h"

namespace platoonlab::study {
namespace {

TEST(ScenarioConfigTest, DefaultsLeaveTheConfigurationAsItWas) {
  const Json config = ConfigToJson(simcore::Params{});
  for (const char* key : {"icv.placement", "icv.positions", "fleet.truck_share",
                          "v2v.loss", "v2v.latency", "lead.manoeuvre",
                          "lead_profile", "platoon.v0_distribution"}) {
    EXPECT_FALSE(config.contains(key)) << key;
  }
}

TEST(ScenarioConfigTest, ProfileAndListsRoundTripThroughTheStore) {
  StudySpec spec;
  spec.algorithms = {simcore::Algorithm::kSD};
  spec.mprs = {0.3};
  spec.iterations = 8;
  ASSERT_TRUE(ApplyParamsJson(Json{{"icv.placement", "explicit"},
                                   {"icv.positions", Json::array({7, 2, 4})},
                                   {"v2v.latency", "table"},
                                   {"v2v.latency_table", "0.25,0.5,0.25"},
                                   {"lead.manoeuvre", "profile"}},
                              "params", &spec.params)
                  .ok());
  ASSERT_TRUE(ApplyLeadProfileJson(
                  Json{{"t_s", {0.0, 1.5, 4.0}}, {"a_mps2", {-1.0, -4.5, 0.5}}},
                  "lead_profile", &spec.params)
                  .ok());
  ASSERT_TRUE(simcore::ValidateParams(spec.params).ok());
  const StudyRow row = NewStudyRow(spec, "alice", "2026-12-01T00:00:00Z");
  const Json stored = Json::parse(row.config_json);
  EXPECT_EQ(stored["icv.positions"], "7,2,4");
  EXPECT_EQ(stored["v2v.latency_table"], "0.25,0.5,0.25");
  StudyPlan plan;
  ASSERT_TRUE(PlanFromRow(row, &plan).ok());
  EXPECT_EQ(plan.params.placement.positions, (std::vector<int>{7, 2, 4}));
  EXPECT_EQ(plan.params.v2v.latency_table,
            (std::vector<double>{0.25, 0.5, 0.25}));
  EXPECT_EQ(plan.params.lead.profile_t_s, spec.params.lead.profile_t_s);
  EXPECT_EQ(plan.params.lead.profile_a_mps2, spec.params.lead.profile_a_mps2);
  // The configuration written again is the stored one, byte for byte.
  EXPECT_EQ(ConfigToJson(plan.params).dump(), row.config_json);
}

TEST(ScenarioConfigTest, BadProfilesAndPositionsAreNamed) {
  simcore::Params p;
  simcore::Status s =
      ApplyLeadProfileJson(Json{{"t_s", {0.0}}}, "lead_profile", &p);
  EXPECT_EQ(s.field(), "lead_profile.a_mps2");
  s = ApplyLeadProfileJson(Json{{"t_s", {0.0}}, {"a_mps2", {1.0}}, {"x", 1}},
                           "lead_profile", &p);
  EXPECT_EQ(s.field(), "lead_profile.x");
  s = ApplyLeadProfileJson(Json{{"t_s", {2.0, 1.0}}, {"a_mps2", {1.0, 1.0}}},
                           "lead_profile", &p);
  EXPECT_EQ(s.field(), "lead_profile.t_s");
  EXPECT_TRUE(p.lead.profile_t_s.empty());  // nothing set
  s = ApplyParamsJson(Json{{"icv.positions", Json::array({2, "x"})}}, "params",
                      &p);
  EXPECT_EQ(s.field(), "params.icv.positions");
  // The request's profile is a field of its own, not a parameter.
  s = ApplyParamsJson(Json{{"lead_profile", Json::object()}}, "params", &p);
  EXPECT_EQ(s.field(), "params.lead_profile");

  simcore::Params listed;
  listed.placement.placement = simcore::IcvPlacement::kExplicit;
  listed.placement.positions = {2, 5, 9};
  EXPECT_TRUE(CheckIcvPositions(listed, {0, 0.1, 0.3}).ok());
  s = CheckIcvPositions(listed, {0.3, 0.4});
  EXPECT_EQ(s.field(), "icv.positions");
  EXPECT_NE(s.message().find("MPR 0.4 makes 4"), std::string::npos)
      << s.message();
}

}  // namespace
}  // namespace platoonlab::study
