// Malformed requests: bad JSON, wrong types, out-of-range values, unknown
// fields, huge numbers, wrong methods, unknown routes. Each gets the right 4xx
// as problem+json naming the field, and the server keeps serving.
#include <gtest/gtest.h>

#include "server_process.h"

namespace platoonlab::testing {
namespace {

struct Case {
  const char* name;
  const char* method;
  std::string path;  // "{id}" is replaced by an existing study's id
  std::string body;
  int status;
  const char* field;  // expected in errors[].field; "" when none
  std::string content_type = "application/json";
  httplib::Headers headers = {};
};

std::string Body(json j) { return j.dump(); }

const json kOk = {{"algorithms", {"SD"}}, {"mpr", {0.5}}, {"iterations", 10}};
json With(const char* key, json value) {
  json j = kOk;
  j[key] = std::move(value);
  return j;
}
json Without(const char* key) {
  json j = kOk;
  j.erase(key);
  return j;
}

std::vector<Case> Cases() {
  const std::string s = "/api/v1/studies";
  return {
      {"truncated JSON", "POST", s, "{\"algorithms\": [\"SD\"", 400, "body"},
      {"JSON array", "POST", s, "[]", 400, "body"},
      {"JSON string", "POST", s, "\"study\"", 400, "body"},
      {"empty body", "POST", s, "", 400, "body"},
      {"trailing garbage", "POST", s, Body(kOk) + "garbage", 400, "body"},
      {"number overflow", "POST", s,
       "{\"algorithms\":[\"SD\"],\"mpr\":[0],\"iterations\":1e999}", 400,
       "body"},
      {"no algorithms", "POST", s, Body(Without("algorithms")), 400,
       "algorithms"},
      {"algorithms a string", "POST", s, Body(With("algorithms", "SD")), 400,
       "algorithms"},
      {"algorithms empty", "POST", s, Body(With("algorithms", json::array())),
       400, "algorithms"},
      {"unknown algorithm", "POST", s, Body(With("algorithms", {"SD", "IDM"})),
       400, "algorithms"},
      {"algorithm twice", "POST", s, Body(With("algorithms", {"SD", "SD"})),
       400, "algorithms"},
      {"algorithm a number", "POST", s, Body(With("algorithms", {1})), 400,
       "algorithms"},
      {"no mpr", "POST", s, Body(Without("mpr")), 400, "mpr"},
      {"mpr step 0", "POST", s,
       Body(With("mpr", {{"from", 0}, {"to", 1}, {"step", 0}})), 400,
       "mpr.step"},
      {"mpr from below 0", "POST", s,
       Body(With("mpr", {{"from", -0.1}, {"to", 1}, {"step", 0.1}})), 400,
       "mpr.from"},
      {"mpr to above 1", "POST", s,
       Body(With("mpr", {{"from", 0}, {"to", 2}, {"step", 0.1}})), 400,
       "mpr.to"},
      {"mpr unknown member", "POST", s,
       Body(
           With("mpr", {{"from", 0}, {"to", 1}, {"step", 0.5}, {"stride", 1}})),
       400, "mpr.stride"},
      {"mpr missing step", "POST", s,
       Body(With("mpr", {{"from", 0}, {"to", 1}})), 400, "mpr.step"},
      {"mpr too many points", "POST", s,
       Body(With("mpr", {{"from", 0}, {"to", 1}, {"step", 1e-6}})), 400,
       "mpr.step"},
      {"mpr list out of range", "POST", s, Body(With("mpr", {0.5, 1.5})), 400,
       "mpr"},
      {"mpr list duplicate", "POST", s, Body(With("mpr", {0.5, 0.5})), 400,
       "mpr"},
      {"mpr list of strings", "POST", s, Body(With("mpr", {"0.5"})), 400,
       "mpr"},
      {"mpr a number", "POST", s, Body(With("mpr", 0.5)), 400, "mpr"},
      {"iterations 0", "POST", s, Body(With("iterations", 0)), 400,
       "iterations"},
      {"iterations fractional", "POST", s, Body(With("iterations", 1.5)), 400,
       "iterations"},
      {"iterations a string", "POST", s, Body(With("iterations", "100")), 400,
       "iterations"},
      {"iterations above the maximum", "POST", s,
       Body(With("iterations", 10'000'001)), 400, "iterations"},
      {"iterations huge", "POST", s,
       "{\"algorithms\":[\"SD\"],\"mpr\":[0],\"iterations\":"
       "99999999999999999999999}",
       400, "iterations"},
      {"iterations 2^64-1", "POST", s,
       "{\"algorithms\":[\"SD\"],\"mpr\":[0],\"iterations\":"
       "18446744073709551615}",
       400, "iterations"},
      {"no iterations", "POST", s, Body(Without("iterations")), 400,
       "iterations"},
      {"seed negative", "POST", s, Body(With("seed", -1)), 400, "seed"},
      {"seed a string", "POST", s, Body(With("seed", "42")), 400, "seed"},
      {"unknown field", "POST", s, Body(With("priority", 9)), 400, "priority"},
      {"name a number", "POST", s, Body(With("name", 7)), 400, "name"},
      {"name too long", "POST", s, Body(With("name", std::string(201, 'n'))),
       400, "name"},
      {"params not an object", "POST", s, Body(With("params", {1, 2})), 400,
       "params"},
      {"unknown parameter", "POST", s, Body(With("params", {{"sd.nope", 1}})),
       400, "params.sd.nope"},
      {"parameter out of range", "POST", s,
       Body(With("params", {{"sd.time_headway_s", -1}})), 400,
       "params.sd.time_headway_s"},
      {"parameter of the wrong type", "POST", s,
       Body(With("params", {{"sd.time_headway_s", "long"}})), 400,
       "params.sd.time_headway_s"},
      {"choice parameter unknown", "POST", s,
       Body(With("params", {{"hv.reaction", "never"}})), 400,
       "params.hv.reaction"},
      {"driver model unknown", "POST", s,
       Body(With("params", {{"hv.model", "krauss"}})), 400, "params.hv.model"},
      {"driver model parameter out of range", "POST", s,
       Body(With("params", {{"hv.model", "idm"}, {"hv.idm.delta", 0}})), 400,
       "params.hv.idm.delta"},
      {"driver model clamp below its lower bound", "POST", s,
       Body(With("params", {{"hv.gipps.max_accel_mps2.min", 3}})), 400,
       "params.hv.gipps.max_accel_mps2.max"},
      {"text/plain body", "POST", s, Body(kOk), 415, "", "text/plain"},
      {"form body", "POST", s, "algorithms=SD", 415, "",
       "application/x-www-form-urlencoded"},
      {"Idempotency-Key too long",
       "POST",
       s,
       Body(kOk),
       400,
       "Idempotency-Key",
       "application/json",
       {{"Idempotency-Key", std::string(201, 'k')}}},
      {"PUT on the collection", "PUT", s, Body(kOk), 405, ""},
      {"DELETE on the collection", "DELETE", s, "", 405, ""},
      {"PATCH on a study", "PATCH", s + "/{id}", "{}", 405, ""},
      {"POST on algorithms", "POST", "/api/v1/algorithms", "{}", 405, ""},
      {"unknown route", "GET", "/api/v1/nope", "", 404, ""},
      {"unknown API version", "GET", "/api/v2/studies", "", 404, ""},
      {"unknown study", "GET", s + "/999999", "", 404, ""},
      {"study id not a number", "GET", s + "/abc", "", 400, "id"},
      {"study id huge", "GET", s + "/99999999999999999999999", "", 400, "id"},
      {"summary of an unknown study", "GET", s + "/424242/summary", "", 404,
       ""},
      {"limit 0", "GET", s + "?limit=0", "", 400, "limit"},
      {"limit above 100", "GET", s + "?limit=101", "", 400, "limit"},
      {"limit not a number", "GET", s + "?limit=ten", "", 400, "limit"},
      {"unknown status", "GET", s + "?status=done", "", 400, "status"},
      {"bad cursor", "GET", s + "?cursor=-5", "", 400, "cursor"},
      {"unknown query parameter", "GET", s + "?sort=name", "", 400, "sort"},
      {"repeated query parameter", "GET", s + "?limit=1&limit=2", "", 400,
       "limit"},
      {"query on algorithms", "GET", "/api/v1/algorithms?verbose=1", "", 400,
       "verbose"},
      {"format xml", "GET", s + "/{id}/iterations?format=xml", "", 400,
       "format"},
      {"algorithm not in the study", "GET",
       s + "/{id}/iterations?algorithm=TKED", "", 400, "algorithm"},
      {"mpr not in the study", "GET", s + "/{id}/crashes?mpr=0.33", "", 400,
       "mpr"},
      {"records cursor garbage", "GET", s + "/{id}/iterations?cursor=xyz", "",
       400, "cursor"},
      {"records cursor past an int", "GET",
       s + "/{id}/iterations?cursor=SD:4294967296:0", "", 400, "cursor"},
      {"crashes cursor car past an int", "GET",
       s + "/{id}/crashes?cursor=SD:0:0:2147483648", "", 400, "cursor"},
      {"records limit above 1000", "GET", s + "/{id}/iterations?limit=1001", "",
       400, "limit"},
      {"trajectory without parameters", "GET", s + "/{id}/trajectory", "", 400,
       "iteration"},
      {"trajectory iteration out of range", "GET",
       s + "/{id}/trajectory?algorithm=SD&mpr=0.5&iteration=10", "", 400,
       "iteration"},
      {"purge not a boolean", "DELETE", s + "/{id}?purge=yes", "", 400,
       "purge"},
  };
}

TEST(MalformedTest, EachGetsTheRight4xxProblemAndTheServerKeepsServing) {
  TempDir dir;
  ServerProcess server(dir.path());
  ASSERT_TRUE(server.Start());
  auto cli = server.Client();
  auto created = cli->Post("/api/v1/studies", kOk.dump(), "application/json");
  ASSERT_EQ(created->status, 201);
  const std::string id = json::parse(created->body)["id"].dump();
  WaitForStudy(*cli, std::stoll(id));

  const json openapi = json::parse(cli->Get("/api/v1/openapi.json")->body);
  const std::vector<Case> cases = Cases();
  ASSERT_GE(cases.size(), 30u);
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    std::string path = c.path;
    if (auto at = path.find("{id}"); at != std::string::npos)
      path.replace(at, 4, id);
    const std::string m = c.method;
    const char* type = c.content_type.c_str();
    httplib::Result res =
        m == "GET"     ? cli->Get(path.c_str(), c.headers)
        : m == "POST"  ? cli->Post(path.c_str(), c.headers, c.body, type)
        : m == "PUT"   ? cli->Put(path.c_str(), c.headers, c.body, type)
        : m == "PATCH" ? cli->Patch(path.c_str(), c.headers, c.body, type)
                       : cli->Delete(path.c_str(), c.headers);
    std::string why;
    ASSERT_TRUE(IsProblem(res, c.status, &why)) << why;
    json problem = json::parse(res->body);
    const auto schema_errors =
        ValidateSchema(openapi, SchemaRef("Problem"), problem);
    EXPECT_TRUE(schema_errors.empty()) << schema_errors[0];
    if (c.status == 405) {
      EXPECT_FALSE(res->get_header_value("Allow").empty());
    }
    if (*c.field) {
      ASSERT_TRUE(problem.contains("errors")) << res->body;
      bool named = false;
      for (const auto& e : problem["errors"]) {
        named = named || e["field"] == c.field;
        EXPECT_FALSE(e["message"].get<std::string>().empty());
      }
      EXPECT_TRUE(named) << "no error names '" << c.field << "': " << res->body;
    }
    // Still serving after every one.
    auto health = cli->Get("/healthz");
    ASSERT_TRUE(health && health->status == 200);
  }
  // Out-of-range messages give the value and the valid range.
  auto res = cli->Post("/api/v1/studies", With("iterations", 0).dump(),
                       "application/json");
  const std::string msg = json::parse(res->body)["errors"][0]["message"];
  EXPECT_NE(msg.find("0 is outside the valid range [1, 10000000]"),
            std::string::npos)
      << msg;
  // Several bad fields are all reported.
  json many = {
      {"algorithms", {"XX"}}, {"mpr", {2}}, {"iterations", -1}, {"seed", "s"}};
  res = cli->Post("/api/v1/studies", many.dump(), "application/json");
  EXPECT_EQ(json::parse(res->body)["errors"].size(), 4u) << res->body;
  EXPECT_EQ(
      cli->Post("/api/v1/studies", kOk.dump(), "application/json")->status,
      201);
}

}  // namespace
}  // namespace platoonlab::testing
