// What the binary was built from, for the provenance of the documents the CLI
// writes and the server serves (reproduce's claims.json, a study's claims).
#ifndef PLATOONLAB_STUDY_BUILD_INFO_H_
#define PLATOONLAB_STUDY_BUILD_INFO_H_

namespace platoonlab::study {

inline constexpr const char* kVersion = "0.1.0";

// The commit the binary is built from ("<sha>" or "<sha>-dirty"); empty
// outside a git checkout. Generated at build time
// (server/cli/git_commit.cmake).
extern const char* const kGitCommit;

}  // namespace platoonlab::study

#include "study/config_json.h"

namespace platoonlab::study {

// kGitCommit as provenance writes it: the string, or null when empty.
Json GitCommitJson();

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_BUILD_INFO_H_
