// Numbers as the service writes them in text (CSV cells, error messages).
#ifndef PLATOONLAB_STUDY_NUMBER_FORMAT_H_
#define PLATOONLAB_STUDY_NUMBER_FORMAT_H_

#include <string>

namespace platoonlab::study {

// A number written the shortest way that reads back exactly (0.1 -> "0.1").
std::string FormatNumber(double v);

}  // namespace platoonlab::study

#endif  // PLATOONLAB_STUDY_NUMBER_FORMAT_H_
