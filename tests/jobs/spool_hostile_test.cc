// A spool that nothing planted can stall or poison: real files, FIFOs and
// symlinks in a temporary folder. Reads take regular files only and never
// block on a FIFO; a result whose values the simulation could not have
// written is refused however good its checksum; the worker resolves its
// paths without following symlinks and refuses values the server would; a
// spool call stuck in the kernel holds up neither its caller nor a stop.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <future>
#include <limits>
#include <nlohmann/json.hpp>

#include "jobs/spool.h"
#include "jobs/spool_check.h"
#include "jobs/spool_io.h"
#include "simcore/simulation.h"
#include "study/config_json.h"

namespace platoonlab::jobs::spool {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

class Dir {
 public:
  Dir() {
    path_ = fs::temp_directory_path() /
            ("platoonlab-hostile-" + std::to_string(getpid()) + "-" +
             std::to_string(counter_++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Dir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

// Opens the FIFO for writing (non-blocking once a reader is there) so that a
// reader stuck in open() returns; used to clean up after old code.
void Unblock(const fs::path& fifo) {
  const int fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
  if (fd >= 0) close(fd);
}

std::vector<simcore::IterationRecord> Simulate(double mpr, int64_t first,
                                               int64_t count) {
  simcore::Params params;
  simcore::Simulator sim(params);
  std::vector<simcore::IterationRecord> records(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i)
    sim.Run(simcore::Algorithm::kSD, mpr, 42, static_cast<uint64_t>(first + i),
            &records[static_cast<size_t>(i)]);
  return records;
}

TEST(SpoolRead, AFifoAtAResultPathDoesNotBlock) {
  Dir d;
  const fs::path fifo = d.path() / "p0-0.res";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  auto read = std::async(std::launch::async, [&] {
    std::string out;
    return ReadFileBounded(fifo.string(), kMaxResultBytes, &out);
  });
  const bool returned = read.wait_for(2s) == std::future_status::ready;
  if (!returned) Unblock(fifo);
  ASSERT_TRUE(returned) << "open() of a FIFO blocked the reader";
  const Status s = read.get();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not a regular file"), std::string::npos)
      << s.ToString();
}

TEST(SpoolRead, ASymlinkIsNotFollowed) {
  Dir d;
  const fs::path target = d.path() / "elsewhere.txt";
  ASSERT_TRUE(WriteFileAtomic(target.string(), "secret").ok());
  fs::create_symlink(target, d.path() / "p0-0.res");
  std::string out;
  const Status s =
      ReadFileBounded((d.path() / "p0-0.res").string(), 1 << 20, &out);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(out, "secret");
}

TEST(SpoolWrite, APlantedFifoAtTheTemporaryNameDoesNotBlock) {
  Dir d;
  const fs::path path = d.path() / "0.task";
  const fs::path tmp = d.path() / ("0.task.tmp." + std::to_string(getpid()));
  ASSERT_EQ(mkfifo(tmp.c_str(), 0644), 0);
  auto write = std::async(std::launch::async,
                          [&] { return WriteFileAtomic(path.string(), "x"); });
  const bool returned = write.wait_for(2s) == std::future_status::ready;
  if (!returned) {
    const int fd = open(tmp.c_str(), O_RDONLY | O_NONBLOCK);
    write.wait();
    if (fd >= 0) close(fd);
  }
  ASSERT_TRUE(returned) << "open() of a planted FIFO blocked the writer";
  EXPECT_TRUE(write.get().ok());
  std::string out;
  ASSERT_TRUE(ReadFileBounded(path.string(), 16, &out).ok());
  EXPECT_EQ(out, "x");
}

// What the simulation writes passes; each kind of poison is refused, naming
// the value.
TEST(ResultValues, RefusesWhatTheSimulationCouldNotHaveWritten) {
  const int n = simcore::Params{}.platoon.n_vehicles;
  auto records = Simulate(0.0, 64, 16);  // MPR 0: crashes, crash rows
  ASSERT_TRUE(CheckRecords(records, 64, 16, n).ok());
  size_t with_crash = 0;
  while (with_crash < records.size() &&
         records[with_crash].crash_records.empty())
    ++with_crash;
  ASSERT_LT(with_crash, records.size());
  auto refused = [&](auto poison, const std::string& word) {
    auto bad = records;
    poison(bad[with_crash]);
    // Still a well-formed, checksummed file: only its values are wrong.
    std::vector<simcore::IterationRecord> back;
    EXPECT_TRUE(
        DecodeResult(EncodeResult(1, 0, 64, bad), 1, 0, 64, 16, &back).ok());
    const Status s = CheckRecords(back, 64, 16, n);
    EXPECT_FALSE(s.ok()) << word;
    EXPECT_NE(s.message().find(word), std::string::npos) << s.ToString();
  };
  refused([](auto& r) { r.energy_loss_j = std::nan(""); }, "NaN");
  refused(
      [](auto& r) { r.min_gap_m = -std::numeric_limits<double>::infinity(); },
      "min_gap_m");
  refused([](auto& r) { r.crash_records.push_back(r.crash_records.front()); },
          "crash rows");
  refused(
      [](auto& r) {
        r.crash_records.push_back(r.crash_records.front());
        ++r.crashes;
      },
      "twice");
  refused([](auto& r) { r.crash_records.front().car = 99; },
          "outside the platoon");
  refused([](auto& r) { r.crash_records.front().energy_loss_j = 1e308; },
          "energy_loss_j");
  refused([](auto& r) { r.layout += 'H'; }, "layout");
  // An iteration outside the chunk.
  auto shifted = records;
  shifted[3].iteration = 9999;
  EXPECT_FALSE(CheckRecords(shifted, 64, 16, n).ok());
}

// A task with a symlink in the spool: the worker writes nothing through it.
TEST(Worker, DoesNotFollowASymlinkInsideTheSpool) {
  Dir spool, outside;
  fs::create_directories(spool.path() / "srv" / "s3" / "b1");
  // results/ points out of the spool.
  fs::create_directory_symlink(outside.path(),
                               spool.path() / "srv" / "s3" / "results");
  Task t;
  t.server_id = "srv";
  t.study_id = 3;
  t.seed = 42;
  t.config_json = study::ConfigToJson(simcore::Params{}).dump();
  t.results_dir = "srv/s3/results";
  t.chunks = {{0, simcore::Algorithm::kSD, 0, 0.5, 0, 2, {}}};
  const fs::path task = spool.path() / "srv" / "s3" / "b1" / "0.task";
  ASSERT_TRUE(WriteFileAtomic(task.string(), TaskToJson(t)).ok());
  EXPECT_FALSE(RunTask(spool.path().string(), task.string(), nullptr).ok());
  EXPECT_TRUE(fs::is_empty(outside.path())) << "wrote through the symlink";
  // The task's folder is the spool's own: its marker says why.
  std::string text;
  ASSERT_TRUE(ReadFileBounded((spool.path() / "srv/s3/b1/0.done").string(),
                              1 << 16, &text)
                  .ok());
  EXPECT_NE(text.find("symlink"), std::string::npos) << text;
  fs::remove(spool.path() / "srv/s3/b1/0.done");
  // The task's own folder through a symlink is refused before anything runs.
  fs::create_directory_symlink(spool.path() / "srv" / "s3" / "b1",
                               spool.path() / "srv" / "s3" / "b2");
  fs::remove(spool.path() / "srv" / "s3" / "results");
  const Status s =
      RunTask(spool.path().string(),
              (spool.path() / "srv/s3/b2/0.task").string(), nullptr);
  EXPECT_EQ(s.code(), Status::Code::kInvalidArgument) << s.ToString();
  EXPECT_FALSE(fs::exists(spool.path() / "srv/s3/b1/0.done"));
  EXPECT_FALSE(fs::exists(spool.path() / "srv/s3/results"));
  // A task file outside the spool.
  const fs::path foreign = outside.path() / "0.task";
  ASSERT_TRUE(WriteFileAtomic(foreign.string(), TaskToJson(t)).ok());
  EXPECT_EQ(RunTask(spool.path().string(), foreign.string(), nullptr).code(),
            Status::Code::kInvalidArgument);
  EXPECT_FALSE(fs::exists(outside.path() / "0.done"));
}

// Values the server would refuse: refused, naming the value, nothing written.
TEST(Worker, RefusesValuesTheServerWouldRefuse) {
  Dir spool;
  fs::create_directories(spool.path() / "srv" / "s3" / "b1");
  Task base;
  base.server_id = "srv";
  base.study_id = 3;
  base.seed = 42;
  base.config_json = study::ConfigToJson(simcore::Params{}).dump();
  base.results_dir = "srv/s3/results";
  base.chunks = {{0, simcore::Algorithm::kSD, 0, 0.5, 0, 2, {}}};
  struct Case {
    std::string what, word;
    Task task;
  };
  std::vector<Case> cases;
  Task t = base;
  t.chunks[0].mpr = 2.0;
  cases.push_back({"mpr 2.0", "2 is outside", t});
  t = base;
  t.chunks[0].mpr = -1e308;
  cases.push_back({"mpr -1e308", "outside the valid range", t});
  t = base;
  auto config = nlohmann::json::parse(base.config_json);
  config["time.dt_s"] = -1.0;
  t.config_json = config.dump();
  cases.push_back({"dt -1", "time.dt_s", t});
  t = base;
  t.chunks[0].count = 1'000'000;
  cases.push_back({"count", "count", t});
  for (const Case& c : cases) {
    const fs::path task = spool.path() / "srv" / "s3" / "b1" / "0.task";
    ASSERT_TRUE(WriteFileAtomic(task.string(), TaskToJson(c.task)).ok());
    const Status s = RunTask(spool.path().string(), task.string(), nullptr);
    EXPECT_EQ(s.code(), Status::Code::kInvalidArgument) << c.what;
    EXPECT_NE(s.ToString().find(c.word), std::string::npos)
        << c.what << ": " << s.ToString();
    EXPECT_FALSE(fs::exists(spool.path() / "srv/s3/b1/0.done")) << c.what;
    EXPECT_FALSE(fs::exists(spool.path() / "srv/s3/results")) << c.what;
  }
}

// A call stuck in the kernel (open() of a FIFO without O_NONBLOCK, as a
// stalled NFS server would hold it): its caller gets "spool stalled" at the
// deadline, later calls fail at once, and Stop and the destructor return.
TEST(SpoolIo, ACallStuckInTheKernelHoldsUpNeitherCallerNorStop) {
  Dir d;
  const fs::path fifo = d.path() / "stuck";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0644), 0);
  const auto start = std::chrono::steady_clock::now();
  {
    SpoolIo io(300ms);
    EXPECT_TRUE(io.Run([] { return Status::Ok(); }).ok());
    EXPECT_FALSE(io.stalled());
    const std::string path = fifo.string();
    Status s = io.Run([path] {
      const int fd = open(path.c_str(), O_RDONLY);  // blocks: no writer
      if (fd >= 0) close(fd);
      return Status::Ok();
    });
    EXPECT_EQ(s.code(), Status::Code::kBusy) << s.ToString();
    EXPECT_NE(s.message().find("spool stalled"), std::string::npos);
    EXPECT_TRUE(io.stalled());
    const auto before = std::chrono::steady_clock::now();
    EXPECT_EQ(io.Run([] { return Status::Ok(); }).code(), Status::Code::kBusy);
    EXPECT_LT(std::chrono::steady_clock::now() - before, 100ms);
    io.Stop();
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, 2s);
  Unblock(fifo);  // lets the left-behind thread finish
  std::this_thread::sleep_for(50ms);
}

TEST(SpoolIo, ResultsComeBackOnlyFromCallsThatEnded) {
  SpoolIo io(1s);
  int out = 0;
  EXPECT_TRUE(io.Call<int>(
                    [](int* v) {
                      *v = 7;
                      return Status::Ok();
                    },
                    &out)
                  .ok());
  EXPECT_EQ(out, 7);
  io.Stop();
  EXPECT_EQ(io.Run([] { return Status::Ok(); }).code(),
            Status::Code::kCancelled);
}

}  // namespace
}  // namespace platoonlab::jobs::spool
