// The batched engine's kernels for the sse2 path (batch_kernel.h; the
// compiler flags of this file are in simcore/CMakeLists.txt).
#include "batch_job.h"

#define SIMCORE_BATCH_SUFFIX Sse2
#define SIMCORE_BATCH_SELECT_TERNARY 1
#include "batch_kernel.h"
