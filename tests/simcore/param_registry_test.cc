#include "simcore/param_registry.h"

#include <gtest/gtest.h>

#include <set>

namespace simcore {
namespace {

TEST(ParamRegistryTest, EveryKeyUniqueDocumentedAndDefaultValid) {
  std::set<std::string> keys;
  for (const ParamInfo& p : ParamRegistry()) {
    EXPECT_TRUE(keys.insert(p.key).second) << p.key;
    EXPECT_FALSE(p.unit.empty()) << p.key;
    EXPECT_FALSE(p.description.empty()) << p.key;
    Params copy;
    EXPECT_TRUE(SetParamValue(copy, p, p.DefaultValue()).ok()) << p.key;
  }
  EXPECT_TRUE(ValidateParams(Params{}).ok());
  for (const char* key :
       {"hv.reaction_time_s.mean", "sd.time_headway_s", "crash.restitution",
        "platoon.n_vehicles", "time.dt_s", "smc.c"}) {
    EXPECT_NE(FindParam(key), nullptr) << key;
  }
}

TEST(ParamRegistryTest, SetFromTextRoundTrips) {
  Params p;
  ASSERT_TRUE(SetParamFromText(p, "sd.time_headway_s", "1.5").ok());
  EXPECT_EQ(p.sd.time_headway_s, 1.5);
  ASSERT_TRUE(SetParamFromText(p, "platoon.n_vehicles", "5").ok());
  EXPECT_EQ(p.platoon.n_vehicles, 5);
  ASSERT_TRUE(SetParamFromText(p, "hv.reaction", "delayed").ok());
  EXPECT_EQ(p.hv.reaction, HvReaction::kDelayed);
  ASSERT_TRUE(SetParamFromText(p, "platoon.headway_mode", "distance").ok());
  EXPECT_EQ(p.platoon.headway_mode, HeadwayMode::kDistance);
  EXPECT_EQ(FindParam("hv.reaction")->FormatValue(1), "delayed");
}

TEST(ParamRegistryTest, ErrorsNameKeyValueAndRange) {
  Params p;
  Status s = SetParamFromText(p, "crash.restitution", "1.5");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "crash.restitution");
  EXPECT_NE(s.message().find("1.5"), std::string::npos);
  EXPECT_NE(s.message().find("[0, 1]"), std::string::npos);
  EXPECT_EQ(p.crash.restitution, 0.0);  // nothing written

  s = SetParamFromText(p, "no.such_key", "1");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "no.such_key");

  for (const char* bad : {"abc", "", "1.5x", "nan", "inf", "1e999"}) {
    EXPECT_FALSE(SetParamFromText(p, "sd.eps_m", bad).ok()) << bad;
  }
  EXPECT_FALSE(SetParamFromText(p, "platoon.n_vehicles", "3.5").ok());
  EXPECT_FALSE(SetParamFromText(p, "platoon.n_vehicles", "1").ok());
  EXPECT_FALSE(SetParamFromText(p, "smc.c", "1").ok());      // [0, 1)
  EXPECT_FALSE(SetParamFromText(p, "time.dt_s", "0").ok());  // [0.001, 1]
  EXPECT_FALSE(SetParamFromText(p, "time.dt_s", "0.0005").ok());
  EXPECT_TRUE(SetParamFromText(p, "time.dt_s", "0.001").ok());
  EXPECT_FALSE(SetParamFromText(p, "hv.reaction", "instant").ok());
}

TEST(ParamRegistryTest, CrossFieldValidation) {
  Params p;
  p.time.dt_s = 0.5;  // not below tau
  Status s = ValidateParams(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "time.dt_s");
  p = Params{};
  p.hv.reaction_time_s.min = 2.0;
  p.hv.reaction_time_s.max = 1.0;
  s = ValidateParams(p);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.field(), "hv.reaction_time_s.max");
  p = Params{};
  p.tked.blocks = 21;  // the 2 s horizon has 20 steps
  EXPECT_EQ(ValidateParams(p).field(), "tked.blocks");
  p.tked.blocks = 20;
  EXPECT_TRUE(ValidateParams(p).ok());
  p = Params{};
  p.sd.eps_m = -3;
  EXPECT_EQ(ValidateParams(p).field(), "sd.eps_m");
}

}  // namespace
}  // namespace simcore
