// Log lines are data: whatever a client put in a request target, a header or
// a name reaches the log as one line of printable text, and the secrets a
// client may put in a query string do not reach it at all.
#ifndef PLATOONLAB_HTTP_LOG_TEXT_H_
#define PLATOONLAB_HTTP_LOG_TEXT_H_

#include <string>
#include <string_view>

namespace platoonlab::http {

// `text` with every control byte (C0, DEL, the C1 range U+0080..U+009F), every
// byte that is not part of valid UTF-8 and the backslash written as \xHH
// (the backslash as \\): one line, nothing a terminal acts on, nothing
// that reads as another line.
std::string EscapeForLog(std::string_view text);

// The request target with the values of sensitive query keys (token,
// access_token, key, api_key, password, secret, ... compared without case,
// after percent-decoding) replaced by "REDACTED".
std::string RedactTarget(std::string_view target);

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_LOG_TEXT_H_
