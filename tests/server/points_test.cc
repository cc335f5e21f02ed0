// Points the filters cannot tell apart are refused at POST (study/points.h):
// a study's MPRs closer than ?mpr='s tolerance get 400 naming mpr, both
// values and the tolerance, and nothing is stored.
#include <gtest/gtest.h>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

TEST(PointsTest, MprsCloserThanTheFiltersToleranceAre400NamingMpr) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start()) << server.Log();
  auto cli = server.Client();
  // As JSON numbers: 0.5000000000001 and 5e-324 are exact doubles.
  for (const std::string& mpr :
       {std::string("[0.5, 0.5000000000001]"), std::string("[5e-324, 0]"),
        std::string("[0, 1, 0.2, 0.2000000000000001]")}) {
    const std::string body =
        R"({"algorithms": ["SD"], "iterations": 1, "mpr": )" + mpr + "}";
    auto r = cli->Post("/api/v1/studies", body, "application/json");
    std::string why;
    ASSERT_TRUE(IsProblem(r, 400, &why)) << why << " " << mpr;
    const json p = json::parse(r->body);
    ASSERT_EQ(p["errors"].size(), 1u) << r->body;
    EXPECT_EQ(p["errors"][0]["field"], "mpr");
    const std::string message = p["errors"][0]["message"];
    EXPECT_NE(message.find("closer than the tolerance 1e-09"),
              std::string::npos)
        << message;
  }
  auto r = cli->Post("/api/v1/studies",
                     R"({"algorithms": ["SD"], "iterations": 1,
                         "mpr": [0.5, 0.5000000000001]})",
                     "application/json");
  EXPECT_NE(
      json::parse(r->body)["errors"][0]["message"].get<std::string>().find(
          "0.5 and 0.5000000000001"),
      std::string::npos)
      << r->body;
  EXPECT_EQ(QueryInt(server.db(), "SELECT COUNT(*) FROM studies"), 0);

  // Points the tolerance apart are kept, and ?mpr= reaches each one.
  r = cli->Post("/api/v1/studies",
                R"({"algorithms": ["SD"], "iterations": 2,
                    "mpr": [0.5, 0.500000002]})",
                "application/json");
  ASSERT_EQ(r->status, 201) << r->body;
  const int64_t id = json::parse(r->body)["id"];
  ASSERT_EQ(WaitForStudy(*cli, id)["status"], "successful");
  for (const auto& [mpr, index] :
       {std::pair<const char*, int>{"0.5", 0}, {"0.500000002", 1}}) {
    auto page = cli->Get(("/api/v1/studies/" + std::to_string(id) +
                          "/iterations?algorithm=SD&mpr=" + mpr)
                             .c_str());
    ASSERT_EQ(page->status, 200) << page->body;
    const json rows = json::parse(page->body)["iterations"];
    ASSERT_EQ(rows.size(), 2u) << page->body;
    for (const json& row : rows) EXPECT_EQ(row["mpr_index"], index) << row;
  }
}

}  // namespace
}  // namespace platoonlab::testing
