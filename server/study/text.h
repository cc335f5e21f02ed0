// Small text helpers of the parsers of study requests and queries (study_spec,
// sweep, the API's /compare): numbers, lists and excerpts for messages.
#ifndef PLATOONLAB_SERVER_STUDY_TEXT_H_
#define PLATOONLAB_SERVER_STUDY_TEXT_H_

#include <string>
#include <string_view>
#include <vector>

namespace platoonlab::study {

// All of `text` as a finite double (std::from_chars); false otherwise.
bool ParseFiniteDouble(std::string_view text, double* out);

// `s` cut at every `sep`: n separators give n + 1 parts, empty ones kept.
std::vector<std::string_view> SplitAt(std::string_view s, char sep);

// A piece of a request in a message: at most 40 bytes of it (37 and "...").
std::string Excerpt(std::string_view text);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_SERVER_STUDY_TEXT_H_
