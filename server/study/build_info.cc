#include "study/build_info.h"

#include <string>

namespace platoonlab::study {

Json GitCommitJson() {
  return std::string(kGitCommit).empty() ? Json(nullptr) : Json(kGitCommit);
}

}  // namespace platoonlab::study
