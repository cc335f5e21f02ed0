// SHA-256 (OpenSSL libcrypto), for API tokens and request hashes.
#ifndef PLATOONLAB_STUDY_SHA256_H_
#define PLATOONLAB_STUDY_SHA256_H_

#include <string>
#include <string_view>

namespace platoonlab::study {

// Lower-case hex SHA-256 of `text`.
std::string Sha256Hex(std::string_view text);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_SHA256_H_
