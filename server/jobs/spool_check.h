// What the spool's files may say. A result file's checksum proves only that
// its writer meant it; these checks make sure what it says is a record the
// simulation could have written, and a task file's values ones the server
// would have accepted.
#ifndef PLATOONLAB_JOBS_SPOOL_CHECK_H_
#define PLATOONLAB_JOBS_SPOOL_CHECK_H_

#include <cstdint>
#include <vector>

#include "jobs/spool.h"
#include "simcore/params.h"
#include "simcore/status.h"
#include "simcore/types.h"

namespace platoonlab::jobs::spool {

// The records of a chunk of `count` iterations from `first` in a platoon of
// `n_vehicles`: iterations first .. first + count - 1 in order; finite
// numbers (min_ttc_s may be +inf: never closing); a layout of n - 1 letters
// H or I; crash rows equal to the crash count, each of a car within the
// platoon (2..n), none twice, with the types the layout gives, finite
// non-negative times and energies summing to the record's energy loss.
// Corruption naming the iteration and the value otherwise.
Status CheckRecords(const std::vector<simcore::IterationRecord>& records,
                    int64_t first, int64_t count, int n_vehicles);

// A task's values as the server would have accepted them: every parameter
// within the registry's range (into `params`), the seed, each chunk's MPR in
// [0, 1], its algorithm's chunk size, its iterations. InvalidArgument naming
// the field and the value otherwise.
Status CheckTask(const Task& task, simcore::Params* params);

}  // namespace platoonlab::jobs::spool

#endif  // PLATOONLAB_JOBS_SPOOL_CHECK_H_
