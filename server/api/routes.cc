// The route table: every endpoint of the service, its handler and whether it
// needs a token. The handlers live by resource: service_handlers.cc (health,
// metrics, OpenAPI, algorithms, authentication), study_handlers.cc (studies
// and their summary), record_handlers.cc (iterations, crashes) and
// trajectory_handler.cc and claims_handler.cc.
#include "api/handlers.h"

namespace platoonlab::api {

Handlers::Handlers(jobs::StudyService* service, store::ReadPool* reads,
                   SummaryCache* summaries, ApiOptions options)
    : service_(service),
      reads_(reads),
      summaries_(summaries),
      options_(std::move(options)),
      trajectories_(std::make_unique<TrajectoryPool>(
          options_.trajectory_workers, options_.trajectory_queue)) {}

void Handlers::Register(Router* router) {
  auto bind = [this](ApiResponse (Handlers::*fn)(ApiRequest&)) {
    return [this, fn](ApiRequest& req) { return (this->*fn)(req); };
  };
  router->SetAuthenticator(
      [this](ApiRequest& req) { return Authenticate(req); });
  router->Add({"GET", "/healthz", bind(&Handlers::Health), false});
  router->Add(
      {"GET", "/metrics", bind(&Handlers::Metrics), options_.metrics_auth});
  router->Add({"GET", "/api/v1/openapi.json", bind(&Handlers::OpenApi), false});
  router->Add({"GET", "/api/v1/algorithms", bind(&Handlers::Algorithms), true});
  router->Add({"GET", "/api/v1/limits", bind(&Handlers::Limits), true});
  router->Add({"GET", "/api/v1/studies", bind(&Handlers::ListStudies), true});
  router->Add({"POST", "/api/v1/studies", bind(&Handlers::CreateStudy), true});
  router->Add({"GET", "/api/v1/studies/{id}", bind(&Handlers::GetStudy), true});
  router->Add(
      {"DELETE", "/api/v1/studies/{id}", bind(&Handlers::DeleteStudy), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/summary", bind(&Handlers::Summary), true});
  router->Add({"GET", "/api/v1/studies/{id}/iterations",
               bind(&Handlers::Iterations), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/crashes", bind(&Handlers::Crashes), true});
  router->Add({"GET", "/api/v1/studies/{id}/trajectory",
               bind(&Handlers::Trajectory), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/claims", bind(&Handlers::Claims), true});
  router->Add(
      {"GET", "/api/v1/studies/{id}/compare", bind(&Handlers::Compare), true});
  // Every point's paired difference to a baseline point (the heatmap's mode).
  router->Add({"GET", "/api/v1/studies/{id}/differences",
               bind(&Handlers::Differences), true});
  // A sensitivity study's document (sensitivity_handler.cc).
  router->Add({"GET", "/api/v1/studies/{id}/sensitivity",
               bind(&Handlers::Sensitivity), true});
}

}  // namespace platoonlab::api
