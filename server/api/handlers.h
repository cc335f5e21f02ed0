// The REST API's handlers (/api/v1/...), on the service's own request types.
#ifndef PLATOONLAB_API_HANDLERS_H_
#define PLATOONLAB_API_HANDLERS_H_

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "api/auth_throttle.h"
#include "api/http_types.h"
#include "api/router.h"
#include "api/study_body_cache.h"
#include "api/summary_cache.h"
#include "api/trajectory_pool.h"
#include "jobs/study_service.h"
#include "store/writer.h"
#include "study/cost_model.h"
#include "study/study_spec.h"

namespace platoonlab::api {

inline constexpr int kDefaultPageSize = 20;  // studies per page
inline constexpr int kMaxPageSize = 100;
inline constexpr int kDefaultRecordPage =
    100;  // iterations/crashes per JSON page
inline constexpr int kMaxRecordPage = 1000;

// The HTTP layer's limits, as GET /api/v1/limits lists them (the HTTP layer
// applies them; the API only reports them).
struct TransportLimits {
  int64_t max_body_bytes = 0;
  int64_t max_header_bytes = 0;
  int64_t max_headers = 0;
  int64_t read_timeout_s = 0;
  int64_t http_threads = 0;
  int64_t max_connections_per_address = 0;  // the cap in force
  int64_t max_idle_connections = 0;
  int64_t keep_alive_timeout_s = 0;
  int64_t max_lagging_readers = 0;  // in force
  int64_t min_send_rate_bytes_per_s = 0;
  int64_t send_rate_window_s = 0;
};

struct ApiOptions {
  bool auth = true;           // false: everyone is the local admin
  bool metrics_auth = false;  // GET /metrics needs a token (when auth is on)
  std::function<std::string()> metrics_text;  // the body of GET /metrics
  study::CostLimits limits;                   // admission by cost
  TransportLimits transport;
  int trajectory_workers = 2;  // [-] /trajectory computations at a time
  int trajectory_queue = 2;    // [-] more waiting for a worker; then 503
};

class Handlers {
 public:
  Handlers(jobs::StudyService* service, store::ReadPool* reads,
           SummaryCache* summaries, ApiOptions options);

  // Registers every route of the API (and /healthz, /metrics) on `router`.
  void Register(Router* router);

  // Resolves the bearer token; the 401 answer when it is missing or unknown.
  std::optional<ApiResponse> Authenticate(ApiRequest& req);

  ApiResponse Algorithms(ApiRequest& req);
  ApiResponse CreateStudy(ApiRequest& req);
  ApiResponse ListStudies(ApiRequest& req);
  ApiResponse GetStudy(ApiRequest& req);
  ApiResponse DeleteStudy(ApiRequest& req);
  ApiResponse Summary(ApiRequest& req);
  ApiResponse Iterations(ApiRequest& req);
  ApiResponse Crashes(ApiRequest& req);
  ApiResponse Trajectory(ApiRequest& req);
  ApiResponse Claims(ApiRequest& req);
  ApiResponse Compare(ApiRequest& req);  // compare_handler.cc
  // Every point against a baseline point (compare_handler.cc).
  ApiResponse Differences(ApiRequest& req);
  ApiResponse OpenApi(ApiRequest& req);
  ApiResponse Health(ApiRequest& req);
  ApiResponse Metrics(ApiRequest& req);
  ApiResponse Limits(ApiRequest& req);

  // A sensitivity study's document (sensitivity_handler.cc).
  ApiResponse Sensitivity(ApiRequest& req);

 private:
  ApiResponse Records(ApiRequest& req, bool crashes);
  // The stored study of (owner, key) when `body` is the request that created
  // it, read under the ranges it was accepted with; nullopt otherwise.
  std::optional<ApiResponse> ReplayUnderWiderRanges(const std::string& body,
                                                    const std::string& owner,
                                                    const std::string& key);
  // The stored study of (owner, key) when `body`, a TKED study that does not
  // name its solver, is the request that created it while lbfgs was the
  // default (hashed with the solver it meant then); nullopt otherwise.
  std::optional<ApiResponse> ReplayUnderFormerSolver(
      const std::string& body, const study::StudySpec& spec,
      const std::string& owner, const std::string& key);
  // The stored study of (owner, key) when its request hash is `spec`'s.
  std::optional<ApiResponse> ReplayIfStored(const study::StudySpec& spec,
                                            const std::string& owner,
                                            const std::string& key);

  jobs::StudyService* service_;
  store::ReadPool* reads_;
  SummaryCache* summaries_;
  ApiOptions options_;
  std::unique_ptr<TrajectoryPool> trajectories_;
  // The texts of the studies polled last (not with Slurm: a study's jobs
  // change without its row).
  std::unique_ptr<StudyBodyCache> study_bodies_ =
      std::make_unique<StudyBodyCache>(64);
  std::unique_ptr<AuthThrottle> auth_throttle_ =
      std::make_unique<AuthThrottle>();
};

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_HANDLERS_H_
