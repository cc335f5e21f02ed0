// The service's parts without sockets: fair-share order, the router's 404/405/
// ETag handling, request validation, the writer's batches and the migrator.
#include <gtest/gtest.h>

#include <map>

#include "api/problem.h"
#include "api/router.h"
#include "api/study_resource.h"
#include "http/log_text.h"
#include "http/static_files.h"
#include "jobs/fair_scheduler.h"
#include "server_process.h"
#include "store/migrations.h"
#include "store/sqlite.h"
#include "store/writer.h"
#include "study/request_hash.h"
#include "study/study_plan.h"

namespace platoonlab {
namespace {

std::shared_ptr<const study::StudyPlan> Plan(int64_t id,
                                             const std::string& owner,
                                             int64_t iterations, int mprs = 1) {
  auto p = std::make_shared<study::StudyPlan>();
  p->id = id;
  p->owner = owner;
  p->iterations = iterations;
  p->algorithms = {simcore::Algorithm::kSD};
  for (int i = 0; i < mprs; ++i) p->mprs.push_back(i / 10.0);
  return p;
}

TEST(FairSchedulerTest, OwnersTakeTurnsAndTheLedgerIsSkipped) {
  jobs::FairScheduler s;
  s.Add(Plan(1, "alice", 64 * 100), {});
  s.Add(Plan(2, "alice", 64 * 100), {});
  s.Add(Plan(3, "bob", 64 * 2), {});
  std::vector<int64_t> order;
  for (int i = 0; i < 6; ++i) order.push_back(s.Next()->plan->id);
  // alice, bob, alice (her other study), bob, alice, alice: bob is done after 2
  // turns.
  EXPECT_EQ(order, (std::vector<int64_t>{1, 3, 2, 3, 1, 2}));
  EXPECT_EQ(s.pending_chunks(), 200 - 4);
  s.Remove(1);
  EXPECT_EQ(s.Next()->plan->id, 2);

  // Resuming: committed ranges are not handed out again; chunks stop at their
  // edges.
  jobs::FairScheduler r;
  r.Add(Plan(7, "carol", 200, 2), {{0, 0, 64}, {0, 128, 64}, {1, 0, 200}});
  std::vector<std::pair<int64_t, int64_t>> chunks;
  while (auto c = r.Next()) chunks.push_back({c->first, c->count});
  EXPECT_EQ(chunks,
            (std::vector<std::pair<int64_t, int64_t>>{{64, 64}, {192, 8}}));
  EXPECT_FALSE(r.Contains(7));
}

TEST(RouterTest, NotFoundMethodNotAllowedEtagAndExceptions) {
  api::Router router;
  router.Add({"GET", "/things/{id}",
              [](api::ApiRequest& req) {
                api::ApiResponse r;
                r.body = "{\"id\":\"" + req.path_params[0] + "\"}";
                return r;
              },
              false});
  router.Add({"POST", "/boom",
              [](api::ApiRequest&) -> api::ApiResponse { throw 42; }, false});
  std::string route;
  api::ApiRequest req;
  req.method = "GET";
  req.path = "/things/7";
  api::ApiResponse r = router.Dispatch(req, &route);
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "{\"id\":\"7\"}");
  EXPECT_EQ(route, "/things/{id}");
  std::string etag;
  for (auto& [k, v] : r.headers) {
    if (k == "ETag") etag = v;
  }
  ASSERT_FALSE(etag.empty());
  req.headers["if-none-match"] = etag;
  EXPECT_EQ(router.Dispatch(req, &route).status, 304);

  req = {};
  req.method = "DELETE";
  req.path = "/things/7";
  r = router.Dispatch(req, &route);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.content_type, "application/problem+json");
  req.path = "/nothing";
  EXPECT_EQ(router.Dispatch(req, &route).status, 404);
  req.method = "POST";
  req.path = "/boom";
  r = router.Dispatch(req, &route);
  EXPECT_EQ(r.status, 500);
  EXPECT_EQ(r.content_type, "application/problem+json");
}

TEST(StudyRequestTest, ValidatesEveryFieldAndRoundTripsThroughTheRow) {
  study::StudySpec spec;
  std::vector<api::FieldError> errors;
  api::ParseStudyRequest(
      R"({"algorithms":["SMC","DB"],"mpr":{"from":0,"to":1,"step":0.25},
                             "iterations":9,"seed":5,"params":{"hv.reaction":"delayed"}})",
      &spec, &errors);
  ASSERT_TRUE(errors.empty()) << errors[0].field << ": " << errors[0].message;
  EXPECT_EQ(spec.mprs, (std::vector<double>{0, 0.25, 0.5, 0.75, 1}));
  study::StudyRow row =
      study::NewStudyRow(spec, "dana", "2026-01-01T00:00:00Z");
  EXPECT_EQ(row.iterations_total, 90);
  study::StudyPlan plan;
  ASSERT_TRUE(study::PlanFromRow(row, &plan).ok());
  EXPECT_EQ(plan.params.hv.reaction, simcore::HvReaction::kDelayed);
  EXPECT_EQ(plan.algorithms, spec.algorithms);
  EXPECT_EQ(study::RequestHash(spec), study::RequestHash(spec));
  spec.seed = 6;
  EXPECT_NE(study::RequestHash(spec), [&] {
    study::StudySpec other = spec;
    other.seed = 5;
    return study::RequestHash(other);
  }());

  errors.clear();
  study::StudySpec bad;
  api::ParseStudyRequest(
      R"({"algorithms":[],"mpr":{"from":0},"iterations":1.0,"x":1})", &bad,
      &errors);
  std::map<std::string, int> fields;
  for (const auto& e : errors) ++fields[e.field];
  EXPECT_EQ(fields, (std::map<std::string, int>{{"algorithms", 1},
                                                {"iterations", 1},
                                                {"mpr.step", 1},
                                                {"mpr.to", 1},
                                                {"x", 1}}));
}

TEST(StoreTest, WriterBatchesAndMigratorRefusesANewerDatabase) {
  testing::TempDir dir;
  const std::string path = dir.File("w.sqlite");
  std::unique_ptr<store::Writer> writer;
  ASSERT_TRUE(store::Writer::Open(path, &writer).ok());
  // A failing op is rolled back alone; the others of its batch commit.
  std::vector<simcore::Status> results(3);
  std::mutex m;
  std::condition_variable cv;
  int done = 0;
  for (int i = 0; i < 3; ++i) {
    writer->Submit(
        [i](store::StudyStore& st) {
          if (i == 1) {
            (void)st.connection().Exec(
                "INSERT INTO tokens (user, sha256_hex, created_at) "
                "VALUES ('x', 'h1', 'now')");
            return simcore::Status::InvalidArgument("op", "fails");
          }
          return st.connection().Exec(
              "INSERT INTO tokens (user, sha256_hex, created_at) VALUES "
              "('u', 'h" +
              std::to_string(i + 10) + "', 'now')");
        },
        [&, i](const simcore::Status& s) {
          std::lock_guard<std::mutex> lock(m);
          results[i] = s;
          ++done;
          cv.notify_one();
        });
  }
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return done == 3; });
  }
  EXPECT_TRUE(results[0].ok());
  EXPECT_FALSE(results[1].ok());
  EXPECT_TRUE(results[2].ok());
  writer->Stop();
  store::Connection db;
  ASSERT_TRUE(store::Connection::Open(path, false, &db).ok());
  store::Statement st;
  ASSERT_TRUE(db.Prepare("SELECT COUNT(*) FROM tokens", &st).ok());
  ASSERT_TRUE(st.Step());
  EXPECT_EQ(st.Int(0), 2);
  st = store::Statement();

  ASSERT_TRUE(db.Exec("PRAGMA user_version = " +
                      std::to_string(store::SchemaVersion() + 1))
                  .ok());
  std::string out;
  EXPECT_EQ(testing::RunCli("serve --listen 127.0.0.1:0 --db " + path, &out),
            1);
  EXPECT_NE(out.find("newer than this binary's"), std::string::npos) << out;
}

TEST(StaticFilesTest, MimeTypesByExtension) {
  EXPECT_EQ(http::MimeTypeFor("a/b.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(http::MimeTypeFor("x.mjs"), "text/javascript; charset=utf-8");
  EXPECT_EQ(http::MimeTypeFor("x.css"), "text/css; charset=utf-8");
  EXPECT_EQ(http::MimeTypeFor("x.svg"), "image/svg+xml");
  EXPECT_EQ(http::MimeTypeFor("x.png"), "image/png");
  EXPECT_EQ(http::MimeTypeFor("x.json"), "application/json");
  EXPECT_EQ(http::MimeTypeFor("x.js.map"), "application/json");
  EXPECT_EQ(http::MimeTypeFor("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(http::MimeTypeFor("LICENSE"), "application/octet-stream");
}

// SQLite's result codes map to Status codes once (store/), and Status codes
// to HTTP once (api/): what a client can retry answers 503 with Retry-After.
TEST(StatusCodeTest, SqliteCodesMapToStatusCodesAndStatusCodesToHttp) {
  using Code = simcore::Status::Code;
  EXPECT_EQ(store::SqliteStatus(SQLITE_BUSY, "m").code(), Code::kBusy);
  EXPECT_EQ(store::SqliteStatus(SQLITE_BUSY_SNAPSHOT, "m").code(), Code::kBusy);
  EXPECT_EQ(store::SqliteStatus(SQLITE_LOCKED, "m").code(), Code::kBusy);
  EXPECT_EQ(store::SqliteStatus(SQLITE_FULL, "m").code(), Code::kIoError);
  EXPECT_EQ(store::SqliteStatus(SQLITE_IOERR_WRITE, "m").code(),
            Code::kIoError);
  EXPECT_EQ(store::SqliteStatus(SQLITE_CORRUPT, "m").code(), Code::kCorruption);
  EXPECT_EQ(store::SqliteStatus(SQLITE_NOTADB, "m").code(), Code::kCorruption);
  EXPECT_EQ(store::SqliteStatus(SQLITE_NOMEM, "m").code(),
            Code::kResourceExhausted);
  EXPECT_EQ(store::SqliteStatus(SQLITE_CONSTRAINT, "m").code(),
            Code::kInternal);
  EXPECT_TRUE(store::SqliteStatus(SQLITE_DONE, "m").ok());
  EXPECT_EQ(store::SqliteStatus(SQLITE_FULL, "disk full").message(),
            "disk full");

  EXPECT_EQ(api::HttpStatusOf(simcore::Status::Busy("db", "m")), 503);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::IoError("db", "m")), 503);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::Cancelled("db", "m")), 503);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::NotFound("id", "m")), 404);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::InvalidArgument("x", "m")), 400);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::Corruption("db", "m")), 500);
  EXPECT_EQ(api::HttpStatusOf(simcore::Status::Internal("db", "m")), 500);
  const api::ApiResponse busy =
      api::StatusProblem(simcore::Status::Busy("db", "database is locked"));
  EXPECT_EQ(busy.status, 503);
  EXPECT_EQ(busy.content_type, api::kProblemContentType);
  bool retry_after = false;
  for (const auto& [name, value] : busy.headers)
    retry_after = retry_after || (name == "Retry-After" && value == "2");
  EXPECT_TRUE(retry_after);
  EXPECT_NE(busy.body.find("storage error: database is locked"),
            std::string::npos);
  const api::ApiResponse broken =
      api::StatusProblem(simcore::Status::Corruption("db", "bad page"));
  EXPECT_EQ(broken.status, 500);
  EXPECT_TRUE(broken.headers.empty());
}

TEST(LogTextTest, ControlBytesAreEscapedAndUtf8Kept) {
  EXPECT_EQ(http::EscapeForLog("GET /\x1b[2J\x07\r\nx"),
            "GET /\\x1b[2J\\x07\\x0d\\x0ax");
  EXPECT_EQ(http::EscapeForLog("a\\b\x7f"), "a\\\\b\\x7f");
  EXPECT_EQ(http::EscapeForLog("Stra\xc3\x9f"
                               "e \xe2\x82\xac"),
            "Stra\xc3\x9f"
            "e \xe2\x82\xac");  // UTF-8 stays
  EXPECT_EQ(http::EscapeForLog("\xc2\x9b"
                               "31m"),
            "\\xc2\\x9b31m");  // C1 CSI
  EXPECT_EQ(http::EscapeForLog("\x9b\xff\xc0\xaf"), "\\x9b\\xff\\xc0\\xaf");
}

TEST(LogTextTest, SensitiveQueryValuesAreRedacted) {
  EXPECT_EQ(http::RedactTarget("/a?token=s1&limit=5&ACCESS_TOKEN=s2"),
            "/a?token=REDACTED&limit=5&ACCESS_TOKEN=REDACTED");
  EXPECT_EQ(
      http::RedactTarget("/a?api%5Fkey=s&x_token=t&password=p&q=secret"),
      "/a?api%5Fkey=REDACTED&x_token=REDACTED&password=REDACTED&q=secret");
  EXPECT_EQ(http::RedactTarget("/no/query"), "/no/query");
  EXPECT_EQ(http::RedactTarget("/a?token"), "/a?token");
}

}  // namespace
}  // namespace platoonlab
