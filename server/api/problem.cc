#include "api/problem.h"

#include "api/summary_json.h"

namespace platoonlab::api {

const char* StatusTitle(int status) {
  switch (status) {
    case 400:
      return "Bad Request";
    case 401:
      return "Unauthorized";
    case 403:
      return "Forbidden";
    case 404:
      return "Not Found";
    case 405:
      return "Method Not Allowed";
    case 406:
      return "Not Acceptable";
    case 408:
      return "Request Timeout";
    case 409:
      return "Conflict";
    case 411:
      return "Length Required";
    case 413:
      return "Content Too Large";
    case 414:
      return "URI Too Long";
    case 415:
      return "Unsupported Media Type";
    case 416:
      return "Range Not Satisfiable";
    case 417:
      return "Expectation Failed";
    case 421:
      return "Misdirected Request";
    case 422:
      return "Unprocessable Content";
    case 429:
      return "Too Many Requests";
    case 431:
      return "Request Header Fields Too Large";
    case 500:
      return "Internal Server Error";
    case 501:
      return "Not Implemented";
    case 503:
      return "Service Unavailable";
    default:
      return status < 500 ? "Client Error" : "Server Error";
  }
}

std::string ProblemBody(int status, const std::string& detail,
                        const std::vector<FieldError>& errors,
                        const std::string& request_id) {
  Json j = Json::object();
  j["type"] = "about:blank";
  j["title"] = StatusTitle(status);
  j["status"] = status;
  j["detail"] = detail.size() <= 1200 ? detail : detail.substr(0, 1200) + "...";
  if (!errors.empty()) {
    Json list = Json::array();
    // Field names and messages may quote a request: each is cut short.
    auto cut = [](const std::string& text, size_t at) {
      return text.size() <= at ? text : text.substr(0, at) + "...";
    };
    for (const FieldError& e : errors)
      list.push_back(
          {{"field", cut(e.field, 200)}, {"message", cut(e.message, 600)}});
    j["errors"] = std::move(list);
  }
  if (!request_id.empty()) j["request_id"] = request_id;
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) +
         "\n";
}

ApiResponse Problem(int status, const std::string& detail) {
  ApiResponse r;
  r.status = status;
  r.content_type = kProblemContentType;
  r.body = ProblemBody(status, detail);
  return r;
}

ApiResponse ValidationProblem(const std::vector<FieldError>& errors) {
  ApiResponse r;
  r.status = 400;
  r.content_type = kProblemContentType;
  std::string detail = "the request has " + std::to_string(errors.size()) +
                       " invalid field" + (errors.size() == 1 ? "" : "s");
  if (!errors.empty())
    detail += ": " + errors[0].field + ": " + errors[0].message;
  r.body = ProblemBody(400, detail, errors);
  return r;
}

int HttpStatusOf(const Status& s) {
  switch (s.code()) {
    case Status::Code::kOk:
      return 200;
    case Status::Code::kInvalidArgument:
      return 400;
    case Status::Code::kNotFound:
      return 404;
    case Status::Code::kBusy:
    case Status::Code::kIoError:
    case Status::Code::kResourceExhausted:
    case Status::Code::kCancelled:
      return 503;
    case Status::Code::kCorruption:
    case Status::Code::kInternal:
      return 500;
  }
  return 500;
}

ApiResponse StatusProblem(const Status& s, const std::string& context) {
  const int status = HttpStatusOf(s);
  // The field, when the error has one (a 500's detail goes only to the log).
  const std::string where = status >= 500 && status != 503 && !s.field().empty()
                                ? s.field() + ": "
                                : "";
  ApiResponse r = Problem(status, context + ": " + where + s.message());
  if (status == 503) r.SetHeader("Retry-After", std::to_string(kRetryAfterS));
  return r;
}

}  // namespace platoonlab::api
