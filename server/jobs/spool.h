// The spool: the directory a cluster executor shares with its compute nodes,
// and the worker contract on it. The server writes task files (what to run);
// `platoonlab worker` runs one and writes each chunk's records as one result
// file, then a completion marker with its exit state. Nothing here touches the
// database: the server's writer ingests result files through the chunk
// ledger. Every file is written aside and renamed into place, so a reader
// sees a whole file or none.
//
//   SPOOL/<server id>/s<study>/results/p<point>-<first>.res
//   SPOOL/<server id>/s<study>/<batch>/<index>.task   (index = array task id)
//   SPOOL/<server id>/s<study>/<batch>/<index>.done   (the marker)
//   SPOOL/<server id>/s<study>/<batch>/<index>.log    (the task's output)
#ifndef PLATOONLAB_JOBS_SPOOL_H_
#define PLATOONLAB_JOBS_SPOOL_H_

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "simcore/status.h"
#include "simcore/types.h"

namespace platoonlab::jobs::spool {

using simcore::Status;

// Versions of the file formats; a reader refuses any other.
inline constexpr int kTaskFormat = 1;
inline constexpr uint32_t kResultFormat = 2;  // 2: the safety measures (0007)

// Bounds on what a reader accepts (hostile or damaged files).
inline constexpr size_t kMaxTaskBytes = 4u << 20;
inline constexpr size_t kMaxResultBytes = 64u << 20;
inline constexpr size_t kMaxTaskChunks = 100'000;

struct TaskChunk {
  int point_index = 0;
  simcore::Algorithm algorithm = simcore::Algorithm::kSD;
  int mpr_index = 0;
  double mpr = 0.0;
  int64_t first = 0;
  int64_t count = 0;
  // A sweep study's values at the chunk's point, set over the task's config
  // (study/sweep.h); empty without a sweep (and then not written).
  std::vector<std::pair<std::string, double>> sweep;
};

struct Task {
  std::string server_id;
  int64_t study_id = 0;
  std::string owner;
  int64_t seed = 0;
  int attempt = 1;          // 1 for the first submission of these chunks
  std::string config_json;  // every resolved parameter (study::ConfigToJson)
  std::string results_dir;  // relative to the spool
  std::vector<TaskChunk> chunks;
};

std::string TaskToJson(const Task& task);
Status ParseTask(std::string_view text, Task* out);

// A task's exit state: "ok" (every chunk's result written) or "failed".
struct Marker {
  std::string state;
  std::string message;
};
std::string MarkerToJson(const Marker& marker);
Status ParseMarker(std::string_view text, Marker* out);

// "p<point>-<first>.res"
std::string ResultName(int point_index, int64_t first);
// "<server>/s<study>": the study's folder, relative to the spool.
std::string StudyDir(const std::string& server_id, int64_t study_id);
// "x/3.task" -> "x/3.done"
std::string MarkerPathOf(const std::string& task_path);

// A result file: header (magic, format version, study, point, first, count,
// payload size), the records in a fixed little-endian binary layout (doubles
// as their IEEE-754 bits, so records come back bit for bit), then the
// SHA-256 of everything before it.
std::string EncodeResult(int64_t study_id, int point_index, int64_t first,
                         const std::vector<simcore::IterationRecord>& records);
// Corruption unless the checksum holds, the header names this chunk and the
// records are iterations first .. first + count - 1.
Status DecodeResult(std::string_view bytes, int64_t study_id, int point_index,
                    int64_t first, int64_t count,
                    std::vector<simcore::IterationRecord>* out);

// Writes `path` aside (a fresh path.tmp.<pid>, O_EXCL | O_NOFOLLOW), syncs
// it, then renames it into place (jobs/spool_fs.h).
Status WriteFileAtomic(const std::string& path, std::string_view data);
// A regular file only, opened O_NOFOLLOW | O_NONBLOCK (a FIFO never blocks):
// NotFound when missing; IoError for a symlink, FIFO, device or folder;
// ResourceExhausted beyond `max_bytes`.
Status ReadFileBounded(const std::string& path, size_t max_bytes,
                       std::string* out);

// Runs the task file at `task_path` (`platoonlab worker`): every chunk whose
// valid result is not in the spool yet, then writes the marker. `progress`
// gets one line per chunk. Every path is resolved under `spool_dir` without
// following symlinks. A task outside the spool, unreadable, or with values
// the server would refuse (jobs/spool_check.h) is InvalidArgument naming
// the value, and nothing is written (a task file that does not parse gets
// a failed marker).
Status RunTask(const std::string& spool_dir, const std::string& task_path,
               const std::function<void(const std::string&)>& progress);

}  // namespace platoonlab::jobs::spool

#endif  // PLATOONLAB_JOBS_SPOOL_H_
