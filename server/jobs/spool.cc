#include "jobs/spool.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "jobs/spool_check.h"
#include "jobs/spool_fs.h"
#include "simcore/param_registry.h"
#include "simcore/record_schema.h"
#include "simcore/simulation.h"
#include "study/config_json.h"
#include "study/sha256.h"

namespace platoonlab::jobs::spool {
namespace {

using nlohmann::json;
using simcore::IterationRecord;

constexpr char kMagic[8] = {'P', 'L', 'R', 'E', 'S', 'U', 'L', 'T'};
constexpr size_t kHeaderBytes = 8 + 4 + 4 + 8 + 8 + 8 + 8;
constexpr size_t kChecksumBytes = 64;  // hex SHA-256
// Per-record bounds: a layout is one letter a car, a crash one a pair.
constexpr uint32_t kMaxLayout = 100'000;

// The record's fields in the order of their table (simcore/record_schema.h):
// int 4 bytes, int64 and double 8 (a double's bits), a string its 4-byte
// length and its bytes, a vehicle type 1 byte.
template <typename T>
constexpr size_t FieldBytes() {
  if constexpr (std::is_same_v<T, int>) return 4;
  if constexpr (std::is_same_v<T, simcore::VehicleType>) return 1;
  return 8;
}
const size_t kCrashBytes = [] {
  size_t n = 0;
  simcore::ForEachField(simcore::CrashFields(), [&n](const auto& f) {
    n += FieldBytes<typename std::decay_t<decltype(f)>::ValueType>();
  });
  return n;
}();

// Little-endian writer and bounded reader of the result layout.
class Out {
 public:
  void U8(uint8_t v) { s_.push_back(static_cast<char>(v)); }
  void U32(uint32_t v) {
    for (int i = 0; i < 4; ++i) U8(static_cast<uint8_t>(v >> (8 * i)));
  }
  void U64(uint64_t v) {
    for (int i = 0; i < 8; ++i) U8(static_cast<uint8_t>(v >> (8 * i)));
  }
  void I64(int64_t v) { U64(static_cast<uint64_t>(v)); }
  void I32(int v) { U32(static_cast<uint32_t>(v)); }
  void F64(double v) { U64(std::bit_cast<uint64_t>(v)); }
  void Bytes(std::string_view b) { s_.append(b); }
  std::string& str() { return s_; }

 private:
  std::string s_;
};

class In {
 public:
  explicit In(std::string_view s) : s_(s) {}
  bool ok() const { return ok_; }
  size_t left() const { return s_.size() - pos_; }
  uint8_t U8() {
    if (!Need(1)) return 0;
    return static_cast<uint8_t>(s_[pos_++]);
  }
  uint32_t U32() {
    uint32_t v = 0;
    if (!Need(4)) return 0;
    for (int i = 0; i < 4; ++i)
      v |= static_cast<uint32_t>(static_cast<uint8_t>(s_[pos_++])) << (8 * i);
    return v;
  }
  uint64_t U64() {
    uint64_t v = 0;
    if (!Need(8)) return 0;
    for (int i = 0; i < 8; ++i)
      v |= static_cast<uint64_t>(static_cast<uint8_t>(s_[pos_++])) << (8 * i);
    return v;
  }
  int64_t I64() { return static_cast<int64_t>(U64()); }
  int I32() { return static_cast<int>(static_cast<int32_t>(U32())); }
  double F64() { return std::bit_cast<double>(U64()); }
  std::string_view Bytes(size_t n) {
    if (!Need(n)) return {};
    std::string_view v = s_.substr(pos_, n);
    pos_ += n;
    return v;
  }

 private:
  bool Need(size_t n) {
    if (!ok_ || left() < n) ok_ = false;
    return ok_;
  }
  std::string_view s_;
  size_t pos_ = 0;
  bool ok_ = true;
};

Status Bad(const std::string& what) {
  return Status::Corruption("result", what);
}

bool ValidType(uint8_t t) {
  return t <= static_cast<uint8_t>(simcore::VehicleType::kICV);
}

// A record's fields, in the order of their table (FieldBytes above).
template <typename Fields, typename Record>
void WriteFields(const Fields& fields, const Record& r, Out* p) {
  simcore::ForEachField(fields, [&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::ValueType;
    const T& v = r.*f.member;
    if constexpr (std::is_same_v<T, int>) {
      p->I32(v);
    } else if constexpr (std::is_same_v<T, int64_t>) {
      p->I64(v);
    } else if constexpr (std::is_same_v<T, double>) {
      p->F64(v);
    } else if constexpr (std::is_same_v<T, std::string>) {
      p->U32(static_cast<uint32_t>(v.size()));
      p->Bytes(v);
    } else {
      static_assert(std::is_same_v<T, simcore::VehicleType>);
      p->U8(static_cast<uint8_t>(v));
    }
  });
}

template <typename Fields, typename Record>
Status ReadFields(const Fields& fields, In* in, Record* r) {
  Status status = Status::Ok();
  simcore::ForEachField(fields, [&](const auto& f) {
    using T = typename std::decay_t<decltype(f)>::ValueType;
    T& v = r->*f.member;
    if (!status.ok()) return;
    if constexpr (std::is_same_v<T, int>) {
      v = in->I32();
    } else if constexpr (std::is_same_v<T, int64_t>) {
      v = in->I64();
    } else if constexpr (std::is_same_v<T, double>) {
      v = in->F64();
    } else if constexpr (std::is_same_v<T, std::string>) {
      const uint32_t n = in->U32();
      if (n > kMaxLayout || n > in->left()) {
        status = Bad(std::string("bad ") + f.name);
        return;
      }
      v = std::string(in->Bytes(n));
    } else {
      static_assert(std::is_same_v<T, simcore::VehicleType>);
      const uint8_t t = in->U8();
      if (!ValidType(t)) {
        status = Bad("bad vehicle type");
        return;
      }
      v = static_cast<simcore::VehicleType>(t);
    }
  });
  return status;
}

}  // namespace

std::string TaskToJson(const Task& t) {
  json j;
  j["format"] = kTaskFormat;
  j["server"] = t.server_id;
  j["study"] = t.study_id;
  j["owner"] = t.owner;
  j["seed"] = t.seed;
  j["attempt"] = t.attempt;
  j["config"] = json::parse(t.config_json);
  j["results"] = t.results_dir;
  json chunks = json::array();
  for (const TaskChunk& c : t.chunks) {
    chunks.push_back({{"point", c.point_index},
                      {"algorithm", simcore::AlgorithmName(c.algorithm)},
                      {"mpr_index", c.mpr_index},
                      {"mpr", c.mpr},
                      {"first", c.first},
                      {"count", c.count}});
    if (!c.sweep.empty()) {
      json sw = json::array();
      for (const auto& [key, value] : c.sweep) sw.push_back({key, value});
      chunks.back()["sweep"] = std::move(sw);
    }
  }
  j["chunks"] = std::move(chunks);
  return j.dump() + "\n";
}

Status ParseTask(std::string_view text, Task* out) {
  if (text.size() > kMaxTaskBytes)
    return Status::ResourceExhausted("task", "task file too large");
  try {
    const json j = json::parse(text);
    if (j.at("format").get<int>() != kTaskFormat) {
      return Status::InvalidArgument(
          "task", "format " + j.at("format").dump() + " is not " +
                      std::to_string(kTaskFormat) +
                      " (server and worker are different versions)");
    }
    Task t;
    t.server_id = j.at("server").get<std::string>();
    t.study_id = j.at("study").get<int64_t>();
    t.owner = j.at("owner").get<std::string>();
    t.seed = j.at("seed").get<int64_t>();
    t.attempt = j.at("attempt").get<int>();
    t.config_json = j.at("config").dump();
    t.results_dir = j.at("results").get<std::string>();
    if (t.results_dir.empty() || t.results_dir[0] == '/' ||
        t.results_dir.find("..") != std::string::npos) {
      return Status::InvalidArgument("task.results",
                                     "must be a path inside the spool");
    }
    const json& chunks = j.at("chunks");
    if (!chunks.is_array() || chunks.empty() ||
        chunks.size() > kMaxTaskChunks) {
      return Status::InvalidArgument(
          "task.chunks", "must list 1.." + std::to_string(kMaxTaskChunks));
    }
    for (const json& c : chunks) {
      TaskChunk tc;
      tc.point_index = c.at("point").get<int>();
      auto a = simcore::ParseAlgorithm(c.at("algorithm").get<std::string>());
      if (!a) return Status::InvalidArgument("task.chunks", "bad algorithm");
      tc.algorithm = *a;
      tc.mpr_index = c.at("mpr_index").get<int>();
      tc.mpr = c.at("mpr").get<double>();
      tc.first = c.at("first").get<int64_t>();
      tc.count = c.at("count").get<int64_t>();
      if (c.contains("sweep")) {
        const json& sw = c.at("sweep");
        if (!sw.is_array() || sw.size() > study::kMaxSweeps)
          return Status::InvalidArgument("task.chunks", "bad sweep");
        for (const json& kv : sw) {
          tc.sweep.emplace_back(kv.at(0).get<std::string>(),
                                kv.at(1).get<double>());
        }
      }
      if (tc.point_index < 0 || tc.first < 0 || tc.count < 1 ||
          tc.count > 1'000'000) {
        return Status::InvalidArgument("task.chunks", "bad chunk range");
      }
      t.chunks.push_back(tc);
    }
    *out = std::move(t);
  } catch (const json::exception& e) {
    return Status::InvalidArgument(
        "task",
        std::string("unreadable: ") + std::string(e.what()).substr(0, 200));
  }
  return Status::Ok();
}

std::string MarkerToJson(const Marker& m) {
  json j;
  j["state"] = m.state;
  j["message"] = m.message;
  return j.dump() + "\n";
}

Status ParseMarker(std::string_view text, Marker* out) {
  try {
    const json j = json::parse(text);
    out->state = j.at("state").get<std::string>();
    out->message = j.at("message").get<std::string>().substr(0, 1000);
  } catch (const json::exception& e) {
    return Status::Corruption("marker", "unreadable");
  }
  return Status::Ok();
}

std::string ResultName(int point_index, int64_t first) {
  std::string name = "p";
  name += std::to_string(point_index);
  name += '-';
  name += std::to_string(first);
  name += ".res";
  return name;
}

std::string StudyDir(const std::string& server_id, int64_t study_id) {
  std::string dir = server_id;
  dir += "/s";
  dir += std::to_string(study_id);
  return dir;
}

std::string MarkerPathOf(const std::string& task_path) {
  const std::string ext = ".task";
  if (task_path.size() > ext.size() &&
      task_path.compare(task_path.size() - ext.size(), ext.size(), ext) == 0) {
    return task_path.substr(0, task_path.size() - ext.size()) + ".done";
  }
  return task_path + ".done";
}

std::string EncodeResult(int64_t study_id, int point_index, int64_t first,
                         const std::vector<IterationRecord>& records) {
  Out p;
  for (const IterationRecord& r : records) {
    p.U64(r.iteration);
    WriteFields(simcore::IterationFields(), r, &p);
    p.U32(static_cast<uint32_t>(r.crash_records.size()));
    for (const simcore::CrashRecord& c : r.crash_records)
      WriteFields(simcore::CrashFields(), c, &p);
  }
  Out h;
  h.Bytes(std::string_view(kMagic, sizeof kMagic));
  h.U32(kResultFormat);
  h.U32(0);
  h.I64(study_id);
  h.I64(point_index);
  h.I64(first);
  h.I64(static_cast<int64_t>(records.size()));
  h.U64(p.str().size());
  std::string out = std::move(h.str());
  out += p.str();
  out += study::Sha256Hex(out);
  return out;
}

Status DecodeResult(std::string_view bytes, int64_t study_id, int point_index,
                    int64_t first, int64_t count,
                    std::vector<IterationRecord>* out) {
  if (bytes.size() < kHeaderBytes + kChecksumBytes)
    return Bad("truncated result file");
  const std::string_view body = bytes.substr(0, bytes.size() - kChecksumBytes);
  if (study::Sha256Hex(body) != bytes.substr(body.size()))
    return Bad("checksum mismatch");
  In in(body);
  if (in.Bytes(sizeof kMagic) != std::string_view(kMagic, sizeof kMagic))
    return Bad("not a result file");
  const uint32_t format = in.U32();
  if (format != kResultFormat) {
    return Bad("format " + std::to_string(format) + " is not " +
               std::to_string(kResultFormat));
  }
  (void)in.U32();
  if (in.I64() != study_id || in.I64() != point_index || in.I64() != first ||
      in.I64() != count) {
    return Bad("the file is of another chunk");
  }
  if (in.U64() != in.left()) return Bad("payload size mismatch");
  std::vector<IterationRecord> records(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i) {
    IterationRecord& r = records[static_cast<size_t>(i)];
    r.iteration = in.U64();
    Status s = ReadFields(simcore::IterationFields(), &in, &r);
    if (!s.ok()) return s;
    const uint32_t crashes = in.U32();
    if (crashes > kMaxLayout || crashes * kCrashBytes > in.left())
      return Bad("bad crash count");
    r.crash_records.resize(crashes);
    for (simcore::CrashRecord& c : r.crash_records) {
      s = ReadFields(simcore::CrashFields(), &in, &c);
      if (!s.ok()) return s;
    }
    if (!in.ok()) return Bad("truncated records");
    if (r.iteration != static_cast<uint64_t>(first + i))
      return Bad("records out of order");
  }
  if (!in.ok() || in.left() != 0) return Bad("trailing bytes");
  *out = std::move(records);
  return Status::Ok();
}

Status WriteFileAtomic(const std::string& path, std::string_view data) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos)
    return WriteFileAtomicAt(AT_FDCWD, path, data);
  Fd dir(open(slash == 0 ? "/" : path.substr(0, slash).c_str(),
              O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0) return Status::IoError(path, std::strerror(errno));
  Status s = WriteFileAtomicAt(dir.get(), path.substr(slash + 1), data);
  return s.ok() ? s : Status::FromCode(s.code(), path, s.message());
}

Status ReadFileBounded(const std::string& path, size_t max_bytes,
                       std::string* out) {
  Status s = ReadFileAt(AT_FDCWD, path, max_bytes, out);
  return s.ok() ? s : Status::FromCode(s.code(), path, s.message());
}

namespace {

// "<spool>/a/b/3.task" -> ("a/b", "3.task"); false outside the spool.
bool SplitUnder(const std::string& spool_dir, const std::string& path,
                std::string* dir, std::string* name) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string root = fs::absolute(spool_dir, ec).lexically_normal();
  const std::string full = fs::absolute(path, ec).lexically_normal();
  if (ec || full.size() <= root.size() + 1 ||
      full.compare(0, root.size(), root) != 0 || full[root.size()] != '/')
    return false;
  const std::string rel = full.substr(root.size() + 1);
  const size_t slash = rel.rfind('/');
  if (slash == std::string::npos || slash == 0) return false;
  *dir = rel.substr(0, slash);
  *name = rel.substr(slash + 1);
  return !name->empty();
}

}  // namespace

Status RunTask(const std::string& spool_dir, const std::string& task_path,
               const std::function<void(const std::string&)>& progress) {
  // Nothing is written (no marker, no result) for a task that cannot be
  // read, lies outside the spool or has values the server would refuse:
  // InvalidArgument. Every path is resolved from the spool root without
  // following a symlink.
  std::string task_dir, task_name;
  if (!SplitUnder(spool_dir, task_path, &task_dir, &task_name)) {
    return Status::InvalidArgument(
        "--task",
        "'" + task_path + "' is not a file inside --spool " + spool_dir);
  }
  Fd root, dir;
  Status s = OpenRoot(spool_dir, &root);
  if (s.ok()) s = OpenDirUnder(root.get(), task_dir, false, &dir);
  std::string text;
  if (s.ok()) s = ReadFileAt(dir.get(), task_name, kMaxTaskBytes, &text);
  if (!s.ok()) return Status::InvalidArgument("--task", s.ToString());
  const std::string marker_name = MarkerPathOf(task_name);
  auto finish = [&](const Status& st) {
    Marker m{st.ok() ? "ok" : "failed", st.ok() ? "" : st.ToString()};
    Status w = WriteFileAtomicAt(dir.get(), marker_name, MarkerToJson(m));
    return st.ok() ? w : st;
  };
  // A task file that does not parse (damaged) gets a marker saying why.
  Task task;
  s = ParseTask(text, &task);
  if (!s.ok()) {
    return finish(
        Status::InvalidArgument("--task", task_path + ": " + s.ToString()));
  }
  simcore::Params params;
  s = CheckTask(task, &params);
  if (!s.ok()) {
    return Status::InvalidArgument("--task", task_path + ": " + s.ToString());
  }
  Fd results;
  s = OpenDirUnder(root.get(), task.results_dir, true, &results);
  if (!s.ok()) return finish(s);
  std::vector<std::pair<std::string, double>> sim_sweep;
  auto sim = std::make_unique<simcore::Simulator>(params);
  for (const TaskChunk& c : task.chunks) {
    simcore::Params chunk_params = params;
    if (!c.sweep.empty()) {
      for (const auto& [key, value] : c.sweep) {
        const simcore::ParamInfo* info = simcore::FindParam(key);
        Status v = info ? simcore::SetParamValue(chunk_params, *info, value)
                        : Status::InvalidArgument(key, "unknown parameter");
        if (v.ok()) v = simcore::ValidateParams(chunk_params);
        if (!v.ok()) {
          return finish(Status::InvalidArgument(
              "--task", task_path + ": chunks.sweep: " + v.ToString()));
        }
      }
    }
    if (c.sweep != sim_sweep) {
      sim = std::make_unique<simcore::Simulator>(chunk_params);
      sim_sweep = c.sweep;
    }
    const std::string name = ResultName(c.point_index, c.first);
    std::string existing;
    std::vector<IterationRecord> records;
    // A chunk delivered by an earlier attempt is not run again.
    if (ReadFileAt(results.get(), name, kMaxResultBytes, &existing).ok() &&
        DecodeResult(existing, task.study_id, c.point_index, c.first, c.count,
                     &records)
            .ok() &&
        CheckRecords(records, c.first, c.count, chunk_params.platoon.n_vehicles)
            .ok()) {
      continue;
    }
    records.assign(static_cast<size_t>(c.count), IterationRecord{});
    sim->RunBatch(c.algorithm, c.mpr, static_cast<uint64_t>(task.seed),
                  static_cast<uint64_t>(c.first),
                  static_cast<uint64_t>(c.count), records.data());
    s = WriteFileAtomicAt(
        results.get(), name,
        EncodeResult(task.study_id, c.point_index, c.first, records));
    if (!s.ok()) return finish(s);
    if (progress) {
      progress(std::string(simcore::AlgorithmName(c.algorithm)) + " mpr " +
               std::to_string(c.mpr) + " iterations " +
               std::to_string(c.first) + ".." +
               std::to_string(c.first + c.count - 1) + " written");
    }
  }
  return finish(Status::Ok());
}

}  // namespace platoonlab::jobs::spool
