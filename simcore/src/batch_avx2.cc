// The batched engine's kernels for the avx2 path (batch_kernel.h; the
// compiler flags of this file are in simcore/CMakeLists.txt).
#include "batch_job.h"

#define SIMCORE_BATCH_SUFFIX Avx2
#include "batch_kernel.h"
