#include "api/openapi.h"

#include <utility>

#include "api/summary_json.h"
#include "simcore/catalogue.h"
#include "simcore/record_schema.h"
#include "study/study_status.h"

namespace platoonlab::api {
namespace {

constexpr const char* kDocument = R"json({
  "openapi": "3.1.0",
  "info": {
    "title": "PlatoonLab study service",
    "version": "1",
    "description": "Monte Carlo studies of an 11-car platoon whose lead brakes hard: submit a study, follow its progress, read its summary, records and recomputed trajectories. Every error is application/problem+json (RFC 9457); every answer carries X-Request-Id, and a 500 shows only that id (the server logs the cause). Limits (GET /api/v1/limits gives the running server's): body 1 MiB (413), header section 16 KiB or 100 fields (431), JSON nesting 64 levels (400), iterations per study and active studies per user (429), a study's predicted cost in weighted vehicle-steps, one chunk's peak memory and its summary's size bound (422, naming the parameters, the prediction and the limit), one traced iteration (422, use platoonlab trace), trajectories computed at once (503 with Retry-After). With auth off, a Host that is not a loopback name or address gets 421 (DNS rebinding)."
  },
  "servers": [{"url": "/"}],
  "components": {
    "securitySchemes": {"bearer": {"type": "http", "scheme": "bearer"}},
    "parameters": {
      "id": {"name": "id", "in": "path", "required": true, "schema": {"type": "integer", "minimum": 1}},
      "algorithm": {"name": "algorithm", "in": "query", "schema": {"type": "string", "enum": "<algorithm names>"}},
      "mpr": {"name": "mpr", "in": "query", "schema": {"type": "number", "minimum": 0, "maximum": 1}},
      "cursor": {"name": "cursor", "in": "query", "description": "opaque; take it from 'next'", "schema": {"type": "string"}},
      "format": {"name": "format", "in": "query", "schema": {"type": "string", "enum": ["json", "csv"], "default": "json"}}
    },
    "responses": {
      "Problem": {"description": "an error", "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}}
    },
    "schemas": {
      "Problem": {
        "type": "object",
        "required": ["type", "title", "status", "detail"],
        "properties": {
          "type": {"type": "string"},
          "title": {"type": "string"},
          "status": {"type": "integer", "minimum": 400, "maximum": 599},
          "detail": {"type": "string"},
          "errors": {"type": "array", "items": {"type": "object", "required": ["field", "message"], "additionalProperties": false,
            "properties": {"field": {"type": "string"}, "message": {"type": "string"}}}},
          "request_id": {"type": "string", "description": "500: the id under which the server logged the cause (also the X-Request-Id header)"},
          "limits": {"type": "array", "description": "422 for cost: each exceeded limit", "items": {"type": "object", "required": ["limit", "parameters", "predicted", "allowed"], "additionalProperties": false,
            "properties": {"limit": {"type": "string", "enum": ["max_study_cost", "max_chunk_memory", "max_summary_bytes"]}, "parameters": {"type": "string"},
              "predicted": {"type": "number"}, "allowed": {"type": "number"}}}},
          "quota": {"type": "string", "enum": ["max_stored_studies_per_owner", "max_stored_bytes_per_owner"], "description": "429 for what an owner keeps: the quota reached (no Retry-After: purge studies to free it)"},
          "limit": {"type": "integer", "description": "429 for what an owner keeps: the quota in force for the owner"},
          "stored_studies": {"type": "integer", "description": "429 for what an owner keeps: the owner's studies not purged"},
          "stored_bytes": {"type": "integer", "description": "429 for what an owner keeps: the bytes counted for them"},
          "purge": {"type": "string", "description": "429 for what an owner keeps: the request that frees it"}
        }
      },
      "Limits": {
        "type": "object",
        "required": ["max_body_bytes", "max_header_bytes", "max_headers", "read_timeout_s", "http_threads", "max_connections_per_address", "max_json_depth", "max_name_bytes", "max_iterations_per_point", "max_mpr_points", "max_study_iterations", "max_active_studies", "max_study_cost", "max_chunk_memory_bytes", "max_summary_bytes", "max_trajectory_cost", "max_trajectory_samples", "trajectory_workers", "trajectory_queue", "summary_cache_bytes", "max_page_size", "max_record_page"],
        "additionalProperties": false,
        "properties": {
          "max_body_bytes": {"type": "integer", "description": "413 above"},
          "max_header_bytes": {"type": "integer", "description": "431 above"},
          "max_headers": {"type": "integer", "description": "431 above"},
          "read_timeout_s": {"type": "integer"},
          "http_threads": {"type": "integer"},
          "max_connections_per_address": {"type": "integer", "description": "connections one client address may hold at once; more get 503 (serve --max-connections-per-address, by default three quarters of http_threads)"},
          "max_idle_connections": {"type": "integer", "description": "connections parked between requests, holding no thread; beyond, the longest-idle closes (serve --max-idle-connections)"},
          "keep_alive_timeout_s": {"type": "integer", "description": "a parked connection with no request for this long closes"},
          "max_lagging_readers": {"type": "integer", "description": "answers at once to clients that read slower than they are written (half of http_threads); beyond, the connection closes"},
          "min_send_rate_bytes_per_s": {"type": "integer", "description": "a lagging client that takes less than this over send_rate_window_s is closed"},
          "send_rate_window_s": {"type": "integer"},
          "failed_auth_burst": {"type": "integer", "description": "wrong tokens from one address answered 401; then 429 with Retry-After"},
          "failed_auth_refill_s": {"type": "integer", "description": "one more failure allowed per this many seconds"},
          "max_json_depth": {"type": "integer", "description": "nesting of arrays and objects in a body; 400 above"},
          "max_name_bytes": {"type": "integer"},
          "max_iterations_per_point": {"type": "integer"},
          "max_mpr_points": {"type": "integer"},
          "max_study_iterations": {"type": "integer", "description": "429 above (serve --max-study-iterations)"},
          "max_active_studies": {"type": "integer", "description": "per user; 429 above (serve --max-active-studies)"},
          "max_stored_studies_per_owner": {"type": "integer", "description": "the caller's quota of studies kept (not purged); 429 at it (serve --max-stored-studies-per-owner, or platoonlab quota set)"},
          "max_stored_bytes_per_owner": {"type": "integer", "description": "the caller's quota of bytes kept; 429 at it (serve --max-stored-mib-per-owner, or platoonlab quota set)"},
          "stored_studies": {"type": "integer", "description": "the caller's studies not purged"},
          "stored_bytes": {"type": "integer", "description": "the bytes counted for them (docs/api.md, Quotas)"},
          "retention_days": {"type": ["number", "null"], "description": "dismissed and failed studies are purged this long after they finished (serve --retention-days); null: kept"},
          "max_study_cost": {"type": "number", "description": "weighted vehicle-steps (iterations x points x cars x ceil(t_max / dt), SD = 1); 422 above (serve --max-study-cost)"},
          "max_chunk_memory_bytes": {"type": "integer", "description": "one chunk's predicted peak memory; 422 above (serve --max-chunk-memory)"},
          "max_summary_bytes": {"type": "integer", "description": "bound of the summary document; 422 above"},
          "max_trajectory_cost": {"type": "number", "description": "one traced iteration, weighted vehicle-steps; 422 above"},
          "max_trajectory_samples": {"type": "integer", "description": "(steps + 1) x cars; 422 above"},
          "trajectory_workers": {"type": "integer"},
          "trajectory_queue": {"type": "integer", "description": "waiting beyond the workers; then 503 with Retry-After"},
          "summary_cache_bytes": {"type": "integer", "description": "least recently used evicted beyond (serve --summary-cache-mib)"},
          "max_page_size": {"type": "integer"},
          "max_record_page": {"type": "integer"}
        }
      },
      "Health": {"type": "object", "required": ["status", "schema_version"], "additionalProperties": false,
        "properties": {"status": {"type": "string", "enum": ["ok", "degraded"]}, "reason": {"type": "string", "enum": ["database locked", "disk full", "I/O error", "spool stalled"], "description": "present when degraded: the storage fault that holds commits back, or (serve --executor slurm) a spool call stuck past its deadline"}, "schema_version": {"type": "integer"}}},
      "Algorithms": {
        "type": "object",
        "required": ["algorithms", "driver_models", "parameters"],
        "additionalProperties": false,
        "properties": {
          "algorithms": {"type": "array", "items": {"type": "object", "required": ["name", "description", "parameters", "cost_weight", "chunk_size_class", "chunk_iterations", "paper"], "additionalProperties": false,
            "properties": {"name": {"type": "string", "enum": "<algorithm names>"}, "description": {"type": "string"},
              "parameters": {"type": "array", "description": "the parameter keys the algorithm reads beyond those every car uses", "items": {"type": "string"}},
              "cost_weight": {"type": "number", "description": "weight of one vehicle-step in the study cost model at the default parameters (SD = 1)"},
              "chunk_size_class": {"type": "string", "enum": ["fast", "slow"]},
              "chunk_iterations": {"type": "integer", "description": "iterations per chunk (one commit each)"},
              "paper": {"type": "boolean", "description": "one of the paper's four algorithms (DB, SD, SMC, TKED; listed first), not one of the literature's baselines (ACC, CACC_PATH, CACC_PLOEG, MS_ACC, MS_CACC)"}}}},
          "driver_models": {"type": "array", "description": "the values of hv.model", "items": {"type": "object", "required": ["name", "description"], "additionalProperties": false,
            "properties": {"name": {"type": "string"}, "description": {"type": "string"}}}},
          "parameters": {"type": "array", "items": {"$ref": "#/components/schemas/Parameter"}}
        }
      },
      "Parameter": {
        "type": "object",
        "required": ["key", "unit", "default", "min", "max", "min_exclusive", "max_exclusive", "kind", "range", "description"],
        "additionalProperties": false,
        "properties": {
          "key": {"type": "string"},
          "unit": {"type": "string"},
          "default": {"type": ["number", "string"]},
          "min": {"type": ["number", "null"]},
          "max": {"type": ["number", "null"]},
          "min_exclusive": {"type": "boolean"},
          "max_exclusive": {"type": "boolean"},
          "kind": {"type": "string", "enum": ["real", "integer", "choice", "list"]},
          "choices": {"type": "array", "items": {"type": "string"}},
          "range": {"type": "string"},
          "description": {"type": "string"}
        }
      },
      "StudyRequest": {
        "type": "object",
        "required": ["algorithms", "mpr", "iterations"],
        "additionalProperties": false,
        "properties": {
          "kind": {"type": "string", "enum": ["grid"], "description": "a grid study (the default); a sensitivity study is a SensitivityRequest"},
          "name": {"type": "string", "maxLength": 200},
          "algorithms": {"type": "array", "minItems": 1, "uniqueItems": true, "items": {"type": "string", "enum": "<algorithm names>"}},
          "mpr": {"oneOf": [
            {"type": "object", "required": ["from", "to", "step"], "additionalProperties": false,
             "properties": {"from": {"type": "number", "minimum": 0, "maximum": 1}, "to": {"type": "number", "minimum": 0, "maximum": 1}, "step": {"type": "number", "exclusiveMinimum": 0}}},
            {"type": "array", "minItems": 1, "maxItems": 1001, "items": {"type": "number", "minimum": 0, "maximum": 1}}]},
          "iterations": {"type": "integer", "minimum": 1, "maximum": 10000000, "description": "per (algorithm, MPR) point"},
          "seed": {"type": "integer", "minimum": 0, "maximum": 9223372036854775807, "default": 42},
          "params": {"type": "object", "description": "{\"<key>\": value} overrides; keys as GET /api/v1/algorithms lists them (a list key as \"2,5,9\" or [2, 5, 9])", "additionalProperties": {"type": ["number", "string", "array"]}},
          "lead_profile": {"type": "object", "description": "the lead's acceleration a(t), piecewise linear (lead.manoeuvre = profile; docs/model.md section 11.4)", "required": ["t_s", "a_mps2"], "additionalProperties": false,
            "properties": {"t_s": {"type": "array", "minItems": 1, "maxItems": 10000, "items": {"type": "number", "minimum": 0, "maximum": 3600}}, "a_mps2": {"type": "array", "minItems": 1, "maxItems": 10000, "items": {"type": "number", "minimum": -20, "maximum": 10}}}},
          "sweep": {"type": "array", "maxItems": 2, "description": "one or two numeric parameters swept besides the MPR (docs/model.md, Sweeps)",
            "items": {"oneOf": [
              {"type": "object", "required": ["key", "from", "to", "step"], "additionalProperties": false,
               "properties": {"key": {"type": "string"}, "from": {"type": "number"}, "to": {"type": "number"}, "step": {"type": "number", "exclusiveMinimum": 0}}},
              {"type": "object", "required": ["key", "values"], "additionalProperties": false,
               "properties": {"key": {"type": "string"}, "values": {"type": "array", "minItems": 1, "maxItems": 1001, "items": {"type": "number"}}}}]}}
        }
      },
      "SensitivityRequest": {
        "type": "object", "required": ["kind"], "additionalProperties": false,
        "description": "a sensitivity study (docs/api.md, Sensitivity studies): each key moved down and up around the base on the same platoons",
        "properties": {
          "kind": {"type": "string", "enum": ["sensitivity"]},
          "name": {"type": "string", "maxLength": 200},
          "algorithm": {"type": "string", "enum": "<algorithm names>", "default": "SD"},
          "mpr": {"type": "number", "minimum": 0, "maximum": 1, "default": 0.5},
          "iterations": {"type": "integer", "minimum": 2, "maximum": 10000000, "default": 1000, "description": "per run"},
          "seed": {"type": "integer", "minimum": 0, "maximum": 9223372036854775807, "default": 42},
          "keys": {"oneOf": [{"type": "array", "minItems": 1, "uniqueItems": true, "items": {"type": "string"}}, {"type": "string", "enum": ["all"]}],
                   "description": "numeric parameters' keys; default the seven of platoonlab sensitivity"},
          "params": {"type": "object", "description": "the base configuration's overrides, as StudyRequest's", "additionalProperties": {"type": ["number", "string", "array"]}},
          "lead_profile": {"type": "object", "description": "as StudyRequest's"}
        }
      },
      "Sensitivity": {
        "type": "object", "required": ["schema", "algorithm", "mpr", "iterations", "seed", "relative_step", "base", "parameters", "partial", "progress", "study", "provenance"],
        "description": "platoonlab.sensitivity/1, as platoonlab sensitivity writes it, with partial, progress and study",
        "properties": {
          "schema": {"type": "string", "enum": ["platoonlab.sensitivity/1"]},
          "algorithm": {"type": "string"}, "mpr": {"type": "number"}, "iterations": {"type": "integer"}, "seed": {"type": "integer"},
          "relative_step": {"type": "number"},
          "base": {"type": "object", "properties": {"crash_rate": {"type": ["number", "null"]}, "mean_energy_loss_per_iteration_kj": {"type": ["number", "null"]}}},
          "parameters": {"type": "array", "items": {"type": "object", "required": ["key", "unit", "base", "step", "down", "up", "one_sided"],
            "properties": {"key": {"type": "string"}, "unit": {"type": "string"}, "base": {"type": "number"}, "step": {"type": "string"},
              "down": {"type": ["object", "null"]}, "up": {"type": ["object", "null"]}, "note": {"type": "string"}, "one_sided": {"type": "boolean"}}}},
          "partial": {"type": "boolean"},
          "progress": {"type": "object", "required": ["status", "iterations_done", "iterations_total"], "properties": {"status": {"type": "string"}, "iterations_done": {"type": "integer"}, "iterations_total": {"type": "integer"}}},
          "study": {"type": "integer"},
          "provenance": {"type": "object"}
        }
      },
      "Study": {
        "type": "object",
        "required": ["id", "name", "owner", "status", "progress", "iterations_done", "iterations_total", "created", "started", "finished", "seed", "algorithms", "mpr", "iterations", "config", "error", "links", "executor"],
        "additionalProperties": false,
        "properties": {
          "id": {"type": "integer", "minimum": 1},
          "name": {"type": "string"},
          "owner": {"type": "string"},
          "status": {"type": "string", "enum": "<study statuses>"},
          "progress": {"type": "integer", "minimum": 0, "maximum": 100},
          "iterations_done": {"type": "integer", "minimum": 0},
          "iterations_total": {"type": "integer", "minimum": 0},
          "created": {"type": "string", "format": "date-time"},
          "started": {"type": ["string", "null"], "format": "date-time"},
          "finished": {"type": ["string", "null"], "format": "date-time"},
          "seed": {"type": "integer", "minimum": 0},
          "algorithms": {"type": "array", "items": {"type": "string", "enum": "<algorithm names>"}},
          "mpr": {"type": "array", "items": {"type": "number", "minimum": 0, "maximum": 1}},
          "iterations": {"type": "integer", "minimum": 1},
          "config": {"type": "object", "additionalProperties": {"type": ["number", "string", "object"]}},
          "sweep": {"type": "array", "description": "a sweep study's sweeps (absent without one)", "items": {"type": "object", "required": ["key", "values"], "additionalProperties": false,
            "properties": {"key": {"type": "string"}, "values": {"type": "array", "items": {"type": "number"}}, "one_at_a_time": {"type": "boolean", "description": "a sensitivity study's: values [base, down, up], one key moved at a time"}}}},
          "kind": {"type": "string", "enum": ["sensitivity"], "description": "a sensitivity study's (absent for a grid study)"},
          "error": {"type": ["string", "null"]},
          "links": {"type": "object", "required": ["self", "summary", "iterations", "crashes"],
            "properties": {"self": {"type": "string"}, "summary": {"type": "string"}, "iterations": {"type": "string"}, "crashes": {"type": "string"}, "sensitivity": {"type": "string"}}},
          "executor": {"type": "string", "enum": ["local", "slurm"], "description": "where the server runs chunks (serve --executor)"},
          "slurm": {"type": "object", "required": ["jobs"], "additionalProperties": false,
            "description": "only with --executor slurm: the study's job arrays, newest last (at most 20)",
            "properties": {"jobs": {"type": "array", "items": {"type": "object", "required": ["id", "array", "state"], "additionalProperties": false,
              "properties": {"id": {"type": "string", "description": "Slurm job id of the array"},
                             "array": {"type": "string", "description": "array index range and throttle, e.g. 0-3%8"},
                             "state": {"type": "string", "enum": ["pending", "running", "finished", "failed", "cancelled"]}}}}}}
        }
      },
      "StudyList": {
        "type": "object", "required": ["studies", "next"], "additionalProperties": false,
        "properties": {"studies": {"type": "array", "items": {"$ref": "#/components/schemas/Study"}}, "next": {"type": ["string", "null"]}}
      },
      "Summary": {
        "type": "object",
        "required": ["schema", "seed", "config", "points"],
        "properties": {
          "schema": {"type": "string", "enum": ["platoonlab.summary/1", "platoonlab.summary/2"]},
          "seed": {"type": "integer"},
          "ssm_params": {"type": "object", "description": "summary/2: the safety measures' parameters (ssm.*), also at their defaults",
            "required": ["ttc_threshold_s", "drac_threshold_mps2", "injury_dv50_mps", "injury_shape"]},
          "partial": {"type": "boolean"},
          "config": {"type": "object"},
          "points": {"type": "array", "items": {"type": "object",
            "required": ["algorithm", "mpr", "iterations", "crashes", "crash_rate", "crash_rate_ci95", "any_crash_probability", "by_car", "energy_histogram"],
            "properties": {
              "algorithm": {"type": "string", "enum": "<algorithm names>"},
              "mpr": {"type": "number"},
              "iterations": {"type": "integer", "minimum": 0},
              "crashes": {"type": "integer", "minimum": 0},
              "crash_rate": {"type": ["number", "null"]},
              "crash_rate_ci95": {"type": "array", "items": {"type": ["number", "null"]}},
              "any_crash_probability": {"type": ["number", "null"]},
              "by_car": {"type": "array", "items": {"type": "object", "required": ["car", "crashes", "probability", "ci95"]}},
              "energy_histogram": {"type": "object", "required": ["edges_kj", "counts"]},
              "ssm": {"$ref": "#/components/schemas/SsmPoint"}
            }}}
        }
      },
      "Measure": {
        "type": "object", "description": "summary/2: one safety measure over the values taken (n of them; null when n = 0, ci95 also when n = 1)",
        "required": ["n", "mean", "ci95", "p5", "median", "p95"], "additionalProperties": false,
        "properties": {"n": {"type": "integer", "minimum": 0}, "mean": {"type": ["number", "null"]},
          "ci95": {"oneOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2}, {"type": "null"}]},
          "p5": {"type": ["number", "null"]}, "median": {"type": ["number", "null"]}, "p95": {"type": ["number", "null"]}}
      },
      "SsmPoint": {
        "type": "object", "description": "summary/2: a point's surrogate safety measures (docs/summary.md); status not_recorded: its records were stored before the measures existed (migration 0007), their columns null",
        "required": ["status", "recorded_iterations", "unrecorded_iterations", "tet_s", "tit_s2", "drac_max_mps2", "drac_conflict_probability", "drac_conflict_ci95", "mttc_min_s", "mttc_none", "recorded_crashes", "unrecorded_crashes", "delta_v_front_mps", "delta_v_rear_mps", "injury_risk", "by_car"],
        "additionalProperties": false,
        "properties": {
          "status": {"type": "string", "enum": ["recorded", "not_recorded", "partly_recorded"]},
          "note": {"type": "string"},
          "recorded_iterations": {"type": "integer", "minimum": 0}, "unrecorded_iterations": {"type": "integer", "minimum": 0},
          "tet_s": {"$ref": "#/components/schemas/Measure"}, "tit_s2": {"$ref": "#/components/schemas/Measure"},
          "drac_max_mps2": {"$ref": "#/components/schemas/Measure"},
          "drac_conflict_probability": {"type": ["number", "null"]},
          "drac_conflict_ci95": {"oneOf": [{"type": "array", "items": {"type": "number"}, "minItems": 2}, {"type": "null"}]},
          "mttc_min_s": {"$ref": "#/components/schemas/Measure"}, "mttc_none": {"type": "integer", "minimum": 0},
          "recorded_crashes": {"type": "integer", "minimum": 0}, "unrecorded_crashes": {"type": "integer", "minimum": 0},
          "delta_v_front_mps": {"$ref": "#/components/schemas/Measure"}, "delta_v_rear_mps": {"$ref": "#/components/schemas/Measure"},
          "injury_risk": {"$ref": "#/components/schemas/Measure"},
          "by_car": {"type": "array", "items": {"type": "object", "required": ["car", "delta_v_front_mps", "delta_v_rear_mps", "injury_risk"], "additionalProperties": false,
            "properties": {"car": {"type": "integer", "minimum": 2}, "delta_v_front_mps": {"$ref": "#/components/schemas/Measure"},
              "delta_v_rear_mps": {"$ref": "#/components/schemas/Measure"}, "injury_risk": {"$ref": "#/components/schemas/Measure"}}}}
        }
      },
      "Iteration": {
        "type": "object",
        "description": "an iteration's record: its key (algorithm, mpr, mpr_index, iteration), then its fields",
        "required": ["algorithm", "mpr", "mpr_index", "iteration"],
        "additionalProperties": false,
        "properties": {
          "algorithm": {"type": "string", "enum": "<algorithm names>"},
          "mpr": {"type": "number"}, "mpr_index": {"type": "integer", "minimum": 0},
          "iteration": {"type": "integer", "minimum": 0}
        }
      },
      "IterationList": {"type": "object", "required": ["iterations", "next"], "additionalProperties": false,
        "properties": {"iterations": {"type": "array", "items": {"$ref": "#/components/schemas/Iteration"}}, "next": {"type": ["string", "null"]}}},
      "Crash": {
        "type": "object",
        "description": "a recorded crash: in /crashes its key (algorithm, mpr, mpr_index, iteration), then its fields",
        "required": [],
        "properties": {
          "algorithm": {"type": "string"}, "mpr": {"type": "number"}, "mpr_index": {"type": "integer"}, "iteration": {"type": "integer"}
        }
      },
      "CrashList": {"type": "object", "required": ["crashes", "next"], "additionalProperties": false,
        "properties": {"crashes": {"type": "array", "items": {"$ref": "#/components/schemas/Crash"}}, "next": {"type": ["string", "null"]}}},
      "Claims": {
        "type": "object",
        "description": "the paper's claims checked on the study's per-iteration records (docs/api.md, Claims)",
        "required": ["schema", "claims", "provenance"],
        "properties": {
          "schema": {"type": "string", "enum": ["platoonlab.claims/1"]},
          "claims": {"type": "array", "items": {"type": "object",
            "required": ["id", "text", "source", "metric", "verdict", "evidence"],
            "properties": {
              "id": {"type": "string", "description": "the claim's number in docs/reproduction.md, as text"},
              "text": {"type": "string"},
              "source": {"type": "string", "description": "the paper's section"},
              "metric": {"type": "string"},
              "verdict": {"type": "string", "enum": ["pass", "fail", "partial", "not_covered", "info"]},
              "evidence": {"type": "object", "description": "the numbers, their 95 % CIs and the test used"}
            }}},
          "provenance": {"type": "object", "description": "version, seed, iterations and every resolved parameter"}
        }
      },
      "Trajectory": {
        "type": "object",
        "required": ["algorithm", "mpr", "iteration", "dt_s", "layout", "cars", "samples", "crashes"],
        "properties": {
          "algorithm": {"type": "string", "enum": "<algorithm names>"},
          "mpr": {"type": "number"}, "iteration": {"type": "integer", "minimum": 0},
          "stream_seed": {"type": "integer"}, "dt_s": {"type": "number"}, "layout": {"type": "string"}, "steps": {"type": "integer"},
          "cars": {"type": "array", "items": {"type": "object", "required": ["car", "type"], "additionalProperties": false,
            "properties": {"car": {"type": "integer", "minimum": 1}, "type": {"type": "string", "enum": ["leader", "HV", "ICV"]}}}},
          "samples": {"type": "array", "items": {"type": "object", "required": ["t", "car", "type", "x", "v", "a", "a_des", "gap", "crash"], "additionalProperties": false,
            "properties": {"t": {"type": "number"}, "car": {"type": "integer", "minimum": 1}, "type": {"type": "string", "enum": ["leader", "HV", "ICV"]},
              "x": {"type": "number"}, "v": {"type": "number"}, "a": {"type": "number"}, "a_des": {"type": ["number", "null"]},
              "gap": {"type": ["number", "null"]}, "crash": {"type": "boolean"}}}},
          "crashes": {"type": "array", "items": {"$ref": "#/components/schemas/Crash"}}
        }
      }
    }
  },
  "security": [{"bearer": []}],
  "paths": {
    "/healthz": {"get": {"summary": "liveness and storage health", "security": [], "responses": {"200": {"description": "up", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Health"}}}}, "503": {"description": "degraded: a storage fault (database locked elsewhere, disk full, I/O error) holds commits back, or a call into the Slurm spool is stuck past its deadline (spool stalled); studies stay running with their progress frozen and go on by themselves once it passes (Retry-After)", "headers": {"Retry-After": {"schema": {"type": "integer"}}}, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Health"}}}}}}},
    "/metrics": {"get": {"summary": "Prometheus text format: queue depth, studies by status, iterations per second, summary cache bytes and evictions, HTTP requests by route and status, request latency histogram; needs a token with serve --metrics-auth", "security": [], "responses": {"200": {"description": "metrics", "content": {"text/plain": {"schema": {"type": "string"}}}},
      "401": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/limits": {"get": {"summary": "every limit of this server", "responses": {
      "200": {"description": "the limits", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Limits"}}}},
      "401": {"$ref": "#/components/responses/Problem"}, "421": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/openapi.json": {"get": {"summary": "this document", "security": [], "responses": {"200": {"description": "OpenAPI 3.1", "content": {"application/json": {"schema": {"type": "object"}}}}}}},
    "/api/v1/algorithms": {"get": {"summary": "the algorithms and every model parameter", "responses": {
      "200": {"description": "algorithms and parameters", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Algorithms"}}}},
      "401": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies": {
      "post": {"summary": "submit a study (stored before the answer)",
        "parameters": [{"name": "Idempotency-Key", "in": "header", "schema": {"type": "string", "minLength": 1, "maxLength": 200}}],
        "requestBody": {"required": true, "content": {"application/json": {"schema": {"oneOf": [{"$ref": "#/components/schemas/StudyRequest"}, {"$ref": "#/components/schemas/SensitivityRequest"}]}}}},
        "responses": {
          "201": {"description": "created", "headers": {"Location": {"schema": {"type": "string"}}}, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Study"}}}},
          "200": {"description": "the study an earlier request with the same Idempotency-Key created", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Study"}}}},
          "400": {"$ref": "#/components/responses/Problem"}, "401": {"$ref": "#/components/responses/Problem"},
          "411": {"$ref": "#/components/responses/Problem"}, "413": {"$ref": "#/components/responses/Problem"},
          "415": {"$ref": "#/components/responses/Problem"},
          "421": {"$ref": "#/components/responses/Problem"},
          "422": {"description": "an Idempotency-Key reused for another request, or a study beyond the cost limits (the member limits gives each prediction and limit)", "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}},
          "429": {"$ref": "#/components/responses/Problem"}, "431": {"$ref": "#/components/responses/Problem"},
          "500": {"$ref": "#/components/responses/Problem"},
          "503": {"description": "storage busy or shutting down; try again after Retry-After", "headers": {"Retry-After": {"schema": {"type": "integer"}}}, "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}}}},
      "get": {"summary": "studies, newest first",
        "parameters": [
          {"name": "status", "in": "query", "schema": {"type": "string", "enum": "<study statuses>"}},
          {"name": "owner", "in": "query", "schema": {"type": "string"}},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "minimum": 1, "maximum": 100, "default": 20}},
          {"$ref": "#/components/parameters/cursor"}],
        "responses": {"200": {"description": "one page", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/StudyList"}}}},
          "400": {"$ref": "#/components/responses/Problem"}, "401": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "one study", "responses": {
        "200": {"description": "the study", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Study"}}}},
        "304": {"description": "not modified (If-None-Match)"},
        "404": {"$ref": "#/components/responses/Problem"}}},
      "delete": {"summary": "cancel (status dismissed, computed records kept); ?purge=true also deletes the records",
        "parameters": [{"name": "purge", "in": "query", "schema": {"type": "boolean", "default": false}}],
        "responses": {
          "200": {"description": "the study after cancelling", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Study"}}}},
          "403": {"$ref": "#/components/responses/Problem"}, "404": {"$ref": "#/components/responses/Problem"},
          "409": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/summary": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "the summary document (byte-identical to platoonlab run --json [--json-schema 2] once successful; partial while running)",
        "parameters": [{"name": "schema", "in": "query", "required": false, "description": "1 (default): platoonlab.summary/1, unchanged; 2: platoonlab.summary/2, with the surrogate safety measures per point and car position",
          "schema": {"type": "integer", "minimum": 1, "maximum": 2}}],
        "responses": {"200": {"description": "summary", "headers": {"ETag": {"schema": {"type": "string"}}},
          "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Summary"}}}},
          "304": {"description": "not modified (If-None-Match)"}, "400": {"$ref": "#/components/responses/Problem"}, "404": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/iterations": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "per-iteration records in (algorithm, mpr_index, iteration) order",
        "parameters": [{"$ref": "#/components/parameters/algorithm"}, {"$ref": "#/components/parameters/mpr"},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 100}},
          {"$ref": "#/components/parameters/cursor"}, {"$ref": "#/components/parameters/format"}],
        "responses": {"200": {"description": "one page (JSON) or every row (CSV with a header row, streamed)",
          "content": {"application/json": {"schema": {"$ref": "#/components/schemas/IterationList"}}, "text/csv": {"schema": {"type": "string"}}}},
          "400": {"$ref": "#/components/responses/Problem"}, "404": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/crashes": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "recorded crashes in (algorithm, mpr_index, iteration, car) order",
        "parameters": [{"$ref": "#/components/parameters/algorithm"}, {"$ref": "#/components/parameters/mpr"},
          {"name": "limit", "in": "query", "schema": {"type": "integer", "minimum": 1, "maximum": 1000, "default": 100}},
          {"$ref": "#/components/parameters/cursor"}, {"$ref": "#/components/parameters/format"}],
        "responses": {"200": {"description": "one page (JSON) or every row (CSV)",
          "content": {"application/json": {"schema": {"$ref": "#/components/schemas/CrashList"}}, "text/csv": {"schema": {"type": "string"}}}},
          "400": {"$ref": "#/components/responses/Problem"}, "404": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/trajectory": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "one iteration recomputed, every car at every step (as platoonlab trace)",
        "parameters": [
          {"name": "algorithm", "in": "query", "required": true, "schema": {"type": "string", "enum": "<algorithm names>"}},
          {"name": "mpr", "in": "query", "required": true, "schema": {"type": "number", "minimum": 0, "maximum": 1}},
          {"name": "iteration", "in": "query", "required": true, "schema": {"type": "integer", "minimum": 0}}],
        "responses": {"200": {"description": "the trajectory", "headers": {"ETag": {"schema": {"type": "string"}}}, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Trajectory"}}}},
          "304": {"description": "not modified (If-None-Match, checked before any work)"},
          "400": {"$ref": "#/components/responses/Problem"}, "404": {"$ref": "#/components/responses/Problem"},
          "422": {"description": "the iteration is beyond max_trajectory_cost or max_trajectory_samples: run platoonlab trace", "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}},
          "503": {"description": "every trajectory worker and queue slot is taken; try again after Retry-After", "headers": {"Retry-After": {"schema": {"type": "integer"}}}, "content": {"application/problem+json": {"schema": {"$ref": "#/components/schemas/Problem"}}}}}}},
    "/api/v1/studies/{id}/claims": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "the paper's claims checked on a successful study (computed once when it finished; claims its algorithms and MPRs cannot decide are not_covered)",
        "responses": {"200": {"description": "the claims document", "headers": {"ETag": {"schema": {"type": "string"}}},
          "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Claims"}}}},
          "304": {"description": "not modified (If-None-Match)"},
          "404": {"$ref": "#/components/responses/Problem"},
          "409": {"$ref": "#/components/responses/Problem"},
          "503": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/compare": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "two points of a study compared, paired by iteration: a - b with its normal 95 % interval and two-sided p",
        "parameters": [
          {"name": "a", "in": "query", "required": true, "schema": {"type": "string"}, "description": "ALGORITHM@MPR, with @KEY=VALUE for every swept key (SD@0.5@hv.reaction_time_s.mean=1.2)"},
          {"name": "b", "in": "query", "required": true, "schema": {"type": "string"}},
          {"name": "metric", "in": "query", "schema": {"type": "string", "enum": ["crash_rate", "any_crash_probability", "mean_crashes_per_iteration", "mean_energy_loss_per_iteration_kj", "energy_loss_per_crash_kj"], "default": "crash_rate"}}],
        "responses": {"200": {"description": "the paired comparison",
          "content": {"application/json": {"schema": {"type": "object", "required": ["a", "b", "metric", "n", "difference", "ci95", "p"],
            "properties": {"a": {"type": "string"}, "b": {"type": "string"}, "metric": {"type": "string"}, "n": {"type": "integer", "minimum": 0},
              "difference": {"type": ["number", "null"]}, "ci95": {"type": ["array", "null"], "items": {"type": "number"}}, "p": {"type": ["number", "null"]},
              "note": {"type": "string"}, "paired": {"type": "string"}}}}}},
          "400": {"$ref": "#/components/responses/Problem"},
          "404": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/differences": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "every point of a study (or those the filters name) against one baseline point, paired by iteration: what /compare?a=POINT&b=BASELINE answers, for all points in one pass over the records",
        "parameters": [
          {"name": "baseline", "in": "query", "required": true, "schema": {"type": "string"}, "description": "ALGORITHM@MPR, with @KEY=VALUE for every swept key"},
          {"name": "metric", "in": "query", "schema": {"type": "string", "enum": ["crash_rate", "any_crash_probability", "mean_crashes_per_iteration", "mean_energy_loss_per_iteration_kj", "energy_loss_per_crash_kj"], "default": "crash_rate"}},
          {"name": "algorithm", "in": "query", "schema": {"type": "string"}, "description": "only this algorithm's points"},
          {"name": "mpr", "in": "query", "schema": {"type": "number"}, "description": "only the points at this MPR; sweep.<key>=value filters likewise"}],
        "responses": {"200": {"description": "one entry per point, in the study's order (algorithm, then sweep point, then MPR)",
          "content": {"application/json": {"schema": {"type": "object", "required": ["baseline", "metric", "points"],
            "properties": {"baseline": {"type": "string"}, "metric": {"type": "string"}, "paired": {"type": "string"},
              "points": {"type": "array", "items": {"type": "object", "required": ["point", "algorithm", "mpr", "n", "difference", "ci95", "p"],
                "properties": {"point": {"type": "string"}, "algorithm": {"type": "string"}, "mpr": {"type": "number"},
                  "sweep": {"type": "object", "additionalProperties": {"type": "number"}}, "n": {"type": "integer", "minimum": 0},
                  "difference": {"type": ["number", "null"]}, "ci95": {"type": ["array", "null"], "items": {"type": "number"}},
                  "p": {"type": ["number", "null"]}, "note": {"type": "string"}}}}}}}}},
          "400": {"$ref": "#/components/responses/Problem"},
          "404": {"$ref": "#/components/responses/Problem"}}}},
    "/api/v1/studies/{id}/sensitivity": {
      "parameters": [{"$ref": "#/components/parameters/id"}],
      "get": {"summary": "a sensitivity study's document (platoonlab.sensitivity/1), partial while it runs",
        "responses": {"200": {"description": "the document", "content": {"application/json": {"schema": {"$ref": "#/components/schemas/Sensitivity"}}}},
          "304": {"description": "not modified (If-None-Match)"},
          "404": {"$ref": "#/components/responses/Problem"}}}}
  }
})json";

// The record schema's fields (simcore/record_schema.h) as required properties
// of `schema`, in column order: type by kind, minimum, description and unit.
template <typename Fields>
void AddRecordFields(const Fields& fields, Json* schema) {
  simcore::ForEachField(fields, [schema](const auto& f) {
    Json p = Json::object();
    switch (f.kind) {
      case simcore::FieldKind::kInt:
      case simcore::FieldKind::kInt64:
        p["type"] = "integer";
        break;
      case simcore::FieldKind::kReal:
        p["type"] = "number";
        break;
      case simcore::FieldKind::kRealOrNone:
      case simcore::FieldKind::kRealOrNull:
        p["type"] = Json::array({"number", "null"});
        break;
      case simcore::FieldKind::kText:
        p["type"] = "string";
        break;
      case simcore::FieldKind::kVehicleType:
        p["type"] = "string";
        p["enum"] = Json::array();
        for (simcore::VehicleType t :
             {simcore::VehicleType::kLeader, simcore::VehicleType::kHV,
              simcore::VehicleType::kICV})
          p["enum"].push_back(simcore::VehicleTypeName(t));
        break;
    }
    if (f.minimum != simcore::kNoMinimum) p["minimum"] = f.minimum;
    p["description"] =
        std::string(f.description) + (std::string_view(f.unit) == "-"
                                          ? std::string()
                                          : " [" + std::string(f.unit) + "]");
    (*schema)["required"].push_back(f.name);
    (*schema)["properties"][f.name] = std::move(p);
  });
}

}  // namespace

const std::string& OpenApiDocument() {
  // Parsed once so that a typo in the literal fails at start-up, not at a
  // client.
  // The status words come from the domain (the one place that spells them),
  // the algorithm names from the catalogue (simcore/catalogue.h).
  static const std::string doc = [] {
    Json statuses = Json::array();
    for (study::StudyStatus s : study::kAllStudyStatuses)
      statuses.push_back(study::Name(s));
    Json algorithms = Json::array();
    for (const simcore::AlgorithmInfo& a : simcore::AlgorithmCatalogue())
      algorithms.push_back(a.name);
    std::string text = kDocument;
    for (const auto& [marker, value] :
         {std::pair<std::string, std::string>{"\"<study statuses>\"",
                                              statuses.dump()},
          {"\"<algorithm names>\"", algorithms.dump()}}) {
      for (size_t at; (at = text.find(marker)) != std::string::npos;)
        text.replace(at, marker.size(), value);
    }
    Json doc = Json::parse(text);
    Json& schemas = doc["components"]["schemas"];
    AddRecordFields(simcore::IterationFields(), &schemas["Iteration"]);
    AddRecordFields(simcore::CrashFields(), &schemas["Crash"]);
    return doc.dump() + "\n";
  }();
  return doc;
}

}  // namespace platoonlab::api
