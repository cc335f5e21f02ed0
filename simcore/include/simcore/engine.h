// The batched step engine's instruction-set paths (docs/model.md section 12):
// which the CPU has, which one runs, and how PLATOONLAB_SIMD forces one. Every
// path computes the same bits (the engine's tests compare them).
#ifndef SIMCORE_ENGINE_H_
#define SIMCORE_ENGINE_H_

#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"
#include "simcore/types.h"

namespace simcore {

enum class SimdPath { kSse2 = 0, kAvx2 = 1, kAvx512 = 2 };

const char* SimdPathName(SimdPath path);  // "sse2", "avx2", "avx512"
// The paths this CPU runs, in that order (sse2 always on x86-64).
std::vector<SimdPath> SupportedSimdPaths();
// "sse2, avx2, avx512": the names of SupportedSimdPaths().
std::string SupportedSimdPathNames();

// The environment variable that forces a path.
inline constexpr const char* kSimdEnv = "PLATOONLAB_SIMD";

// Reads PLATOONLAB_SIMD once: unset or empty, the best path of this CPU;
// otherwise the path it names, or an error naming the value and this CPU's
// paths (the CLI exits with 2). Sets the path every simulator uses from then
// on.
Status SelectSimdPathFromEnvironment();
// The path the engine runs now.
SimdPath ActiveSimdPath();
// Sets it (tests compare paths); the CPU must support `path`.
Status SetSimdPath(SimdPath path);

// Whether Simulator::RunBatch runs `algorithm` under `params` in the batched
// engine (its catalogue row has a batched kernel and the driver model is the
// paper's); otherwise it runs the scalar reference, iteration by iteration.
bool BatchedEngineRuns(const Params& params, Algorithm algorithm);

}  // namespace simcore

#endif  // SIMCORE_ENGINE_H_
