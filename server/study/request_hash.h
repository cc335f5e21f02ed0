// The identity of a study request, for Idempotency-Key: the same validated
// request gives the same hash, whatever the order or spelling of its JSON.
#ifndef PLATOONLAB_STUDY_REQUEST_HASH_H_
#define PLATOONLAB_STUDY_REQUEST_HASH_H_

#include <string>

#include "study/study_spec.h"

namespace platoonlab::study {

// SHA-256 (hex) of the validated request in canonical form (name, algorithms,
// MPRs, iterations, seed and every resolved parameter). Stored with the key:
// its form must not change, or replays of stored keys would conflict.
std::string RequestHash(const StudySpec& spec);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_REQUEST_HASH_H_
