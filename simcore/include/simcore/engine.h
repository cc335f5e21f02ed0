// The batched step engine's instruction-set paths (docs/model.md section 12):
// which the CPU has, which one runs, and how PLATOONLAB_SIMD forces one. Every
// path computes the same bits (the engine's tests compare them).
#ifndef SIMCORE_ENGINE_H_
#define SIMCORE_ENGINE_H_

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "simcore/params.h"
#include "simcore/status.h"
#include "simcore/types.h"

namespace simcore {

enum class SimdPath { kSse2 = 0, kAvx2 = 1, kAvx512 = 2 };

// The vector units of a CPU that the paths need (avx512: F, DQ and VL).
struct CpuFeatures {
  bool sse2 = false;
  bool avx2 = false;
  bool avx512 = false;
};
// This CPU's.
CpuFeatures ThisCpuFeatures();
// The path the engine takes on a CPU with `cpu` unless PLATOONLAB_SIMD forces
// one: its widest, AVX-512 or AVX2; without AVX2 none (std::nullopt): the
// scalar reference runs every algorithm, since the SSE2 kernels are slower
// than it (docs/model.md section 12). A pure function of `cpu`.
std::optional<SimdPath> DefaultSimdPath(const CpuFeatures& cpu);

const char* SimdPathName(SimdPath path);  // "sse2", "avx2", "avx512"
// The paths this CPU runs, in that order (sse2 always on x86-64).
std::vector<SimdPath> SupportedSimdPaths();
// "sse2, avx2, avx512": the names of SupportedSimdPaths().
std::string SupportedSimdPathNames();

// The environment variable that forces a path.
inline constexpr const char* kSimdEnv = "PLATOONLAB_SIMD";

// Reads PLATOONLAB_SIMD once: unset or empty, this CPU's default
// (DefaultSimdPath); otherwise the path it names (sse2 included), or an error
// naming the value and this CPU's paths (the CLI exits with 2). Sets the path
// every simulator uses from then on.
Status SelectSimdPathFromEnvironment();
// The path the engine runs now; std::nullopt: none, the scalar reference runs
// every algorithm (the default without AVX2).
std::optional<SimdPath> ActiveSimdPath();
// What `run` reports: "batched on the avx512 path", or "scalar (no AVX2)".
std::string ActiveEngineName();
// Sets it (tests compare paths); the CPU must support `path`.
Status SetSimdPath(SimdPath path);

// Whether the batched engine models `algorithm` under `params` (its catalogue
// row has a batched kernel and the driver model is the paper's) within
// kMaxBatchStateBytes: then Simulator::RunBatch runs it there, on
// ActiveSimdPath() (when there is one); otherwise it runs the scalar
// reference, iteration by iteration (the same records).
bool BatchedEngineRuns(const Params& params, Algorithm algorithm);
// The arrays of kLanes lanes of one batched point ([car][lane], the delayed
// speeds [car][slot][lane]) [bytes]. Past kMaxBatchStateBytes (a long HV
// reaction at a small dt, many cars) the point runs scalar, whose history is
// a lane's: a worker's memory stays what the cost model admitted.
size_t BatchStateBytes(const Params& params);
inline constexpr size_t kMaxBatchStateBytes = size_t{4} << 20;

}  // namespace simcore

#endif  // SIMCORE_ENGINE_H_
