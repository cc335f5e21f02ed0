// GET /api/v1/openapi.json: the OpenAPI 3.1 description of the whole API. The
// server tests check real responses against the schemas declared here.
#ifndef PLATOONLAB_API_OPENAPI_H_
#define PLATOONLAB_API_OPENAPI_H_

#include <string>

namespace platoonlab::api {

const std::string& OpenApiDocument();

}  // namespace platoonlab::api

#endif  // PLATOONLAB_API_OPENAPI_H_
