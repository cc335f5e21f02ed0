// platoonlab serve's options: the flags, their defaults, their validation and
// their help text, apart from the wiring that uses them (serve_command.cc).
#ifndef PLATOONLAB_CLI_SERVE_OPTIONS_H_
#define PLATOONLAB_CLI_SERVE_OPTIONS_H_

#include <cstdint>
#include <string>

#include "http/server.h"
#include "jobs/slurm_executor.h"
#include "jobs/study_service.h"
#include "study/cost_model.h"

namespace platoonlab::cli {

struct ServeOptions {
  http::HttpOptions http;     // --listen, --http-threads, ...
  bool auth = false;          // from --auth, --listen, --trust-proxy
  bool metrics_auth = false;  // --metrics-auth
  std::string db_path = "platoonlab.sqlite";  // --db
  std::string web = "web";                    // --web
  std::string executor = "local";             // --executor local|slurm
  int workers = 1;                            // --workers (local executor)
  jobs::ServiceOptions service;               // --max-study-iterations, ...
  jobs::SlurmOptions slurm;         // --spool, --slurm-* (slurm executor)
  study::CostLimits limits;         // --max-study-cost, --max-chunk-memory
  int64_t summary_cache_bytes = 0;  // --summary-cache-mib
  // --malloc-arenas: glibc's malloc arenas (M_ARENA_MAX); 0 leaves glibc's
  // own choice (8 per core, or MALLOC_ARENA_MAX from the environment).
  int malloc_arenas = 2;
};

// The usage lines of `serve` (platoonlab help shows them).
const char* ServeUsage();

// Parses argv[2...] into `out`. On bad input prints "platoonlab: <field>:
// <message>" and returns false (the command exits with kExitUsage).
bool ParseServeOptions(int argc, char** argv, ServeOptions* out);

}  // namespace platoonlab::cli

#endif  // PLATOONLAB_CLI_SERVE_OPTIONS_H_
