// A JSON answer: compact, invalid UTF-8 replaced, one trailing newline.
#ifndef PLATOONLAB_API_JSON_RESPONSE_H_
#define PLATOONLAB_API_JSON_RESPONSE_H_

#include "api/http_types.h"
#include "api/summary_json.h"

namespace platoonlab::api {

inline ApiResponse JsonResponse(int status, const Json& body) {
  ApiResponse r;
  r.status = status;
  r.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
           "\n";
  return r;
}

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_JSON_RESPONSE_H_
