// The worker contract's files: a result file brings a chunk's records back bit
// for bit, and anything else (a flipped byte, another chunk's file, a cut
// file, another format version) is refused before it could be ingested; task
// files and markers read back what was written; a worker run over a real
// spool folder writes the same records as the simulator does in process.
#include "jobs/spool.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "simcore/simulation.h"
#include "study/config_json.h"

namespace platoonlab::jobs::spool {
namespace {

std::vector<simcore::IterationRecord> Simulate(
    simcore::Algorithm algorithm, double mpr, int64_t first, int64_t count,
    const simcore::Params& params = simcore::Params{}) {
  simcore::Simulator sim(params);
  std::vector<simcore::IterationRecord> records(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i)
    sim.Run(algorithm, mpr, 42, static_cast<uint64_t>(first + i),
            &records[static_cast<size_t>(i)]);
  return records;
}

// Field by field, doubles by their bits.
void ExpectSame(const std::vector<simcore::IterationRecord>& a,
                const std::vector<simcore::IterationRecord>& b) {
  ASSERT_EQ(a.size(), b.size());
  auto bits = [](double v) {
    uint64_t u;
    std::memcpy(&u, &v, sizeof u);
    return u;
  };
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].iteration, b[i].iteration);
    EXPECT_EQ(a[i].stream_seed, b[i].stream_seed);
    EXPECT_EQ(a[i].layout, b[i].layout);
    EXPECT_EQ(a[i].crashes, b[i].crashes);
    EXPECT_EQ(bits(a[i].energy_loss_j), bits(b[i].energy_loss_j));
    EXPECT_EQ(bits(a[i].min_gap_m), bits(b[i].min_gap_m));
    EXPECT_EQ(bits(a[i].min_ttc_s), bits(b[i].min_ttc_s));
    EXPECT_EQ(a[i].steps, b[i].steps);
    EXPECT_EQ(a[i].contacts, b[i].contacts);
    EXPECT_EQ(a[i].solver_evaluations, b[i].solver_evaluations);
    ASSERT_EQ(a[i].crash_records.size(), b[i].crash_records.size());
    for (size_t c = 0; c < a[i].crash_records.size(); ++c) {
      EXPECT_EQ(a[i].crash_records[c].car, b[i].crash_records[c].car);
      EXPECT_EQ(bits(a[i].crash_records[c].impact_speed_mps),
                bits(b[i].crash_records[c].impact_speed_mps));
      EXPECT_EQ(a[i].crash_records[c].striker_type,
                b[i].crash_records[c].striker_type);
    }
  }
}

TEST(ResultFile, RoundTripsRecordsBitForBit) {
  // MPR 0 (all human drivers) crashes often: crash records are covered.
  const auto records = Simulate(simcore::Algorithm::kSD, 0.0, 128, 64);
  size_t crashes = 0;
  for (const auto& r : records) crashes += r.crash_records.size();
  ASSERT_GT(crashes, 0u);
  const std::string bytes = EncodeResult(7, 3, 128, records);
  std::vector<simcore::IterationRecord> back;
  ASSERT_TRUE(DecodeResult(bytes, 7, 3, 128, 64, &back).ok());
  ExpectSame(records, back);
}

TEST(ResultFile, RefusesDamagedOrForeignFiles) {
  const auto records = Simulate(simcore::Algorithm::kDB, 0.5, 0, 8);
  const std::string bytes = EncodeResult(1, 0, 0, records);
  std::vector<simcore::IterationRecord> out;
  EXPECT_TRUE(DecodeResult(bytes, 1, 0, 0, 8, &out).ok());
  for (size_t at : {size_t{0}, size_t{9}, bytes.size() / 2, bytes.size() - 1}) {
    std::string flipped = bytes;
    flipped[at] = static_cast<char>(flipped[at] ^ 0x20);
    EXPECT_EQ(DecodeResult(flipped, 1, 0, 0, 8, &out).code(),
              simcore::Status::Code::kCorruption)
        << "byte " << at;
  }
  EXPECT_FALSE(
      DecodeResult(bytes.substr(0, bytes.size() - 10), 1, 0, 0, 8, &out).ok());
  EXPECT_FALSE(DecodeResult("", 1, 0, 0, 8, &out).ok());
  // Valid file, another chunk.
  EXPECT_FALSE(DecodeResult(bytes, 2, 0, 0, 8, &out).ok());
  EXPECT_FALSE(DecodeResult(bytes, 1, 1, 0, 8, &out).ok());
  EXPECT_FALSE(DecodeResult(bytes, 1, 0, 64, 8, &out).ok());
  EXPECT_FALSE(DecodeResult(bytes, 1, 0, 0, 7, &out).ok());
}

TEST(TaskFile, RoundTripsAndRefusesPathsOutsideTheSpool) {
  Task t;
  t.server_id = "abc123";
  t.study_id = 9;
  t.owner = "alice";
  t.seed = 77;
  t.attempt = 2;
  t.config_json = study::ConfigToJson(simcore::Params{}).dump();
  t.results_dir = "abc123/s9/results";
  t.chunks = {{4, simcore::Algorithm::kSMC, 1, 0.1 + 0.2, 64, 36, {}}};
  Task back;
  ASSERT_TRUE(ParseTask(TaskToJson(t), &back).ok());
  EXPECT_EQ(back.owner, "alice");
  EXPECT_EQ(back.attempt, 2);
  ASSERT_EQ(back.chunks.size(), 1u);
  EXPECT_EQ(back.chunks[0].mpr, 0.1 + 0.2);  // exactly
  EXPECT_EQ(back.chunks[0].algorithm, simcore::Algorithm::kSMC);
  t.results_dir = "../elsewhere";
  EXPECT_FALSE(ParseTask(TaskToJson(t), &back).ok());
  EXPECT_FALSE(ParseTask("{\"format\": 2}", &back).ok());
  EXPECT_FALSE(ParseTask("[", &back).ok());
}

TEST(Worker, RunsATaskIntoTheSpoolAndMarksIt) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("platoonlab-spool-test-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "b1");
  Task t;
  t.server_id = "srv";
  t.study_id = 3;
  t.seed = 42;
  t.config_json = study::ConfigToJson(simcore::Params{}).dump();
  t.results_dir = "srv/s3/results";
  t.chunks = {{0, simcore::Algorithm::kSD, 0, 0.0, 0, 5, {}},
              {1, simcore::Algorithm::kSD, 1, 1.0, 5, 3, {}}};
  const std::string task_path = (dir / "b1" / "0.task").string();
  ASSERT_TRUE(WriteFileAtomic(task_path, TaskToJson(t)).ok());
  const simcore::Status run = RunTask(dir.string(), task_path, nullptr);
  ASSERT_TRUE(run.ok()) << run.message();
  std::string text;
  ASSERT_TRUE(ReadFileBounded(MarkerPathOf(task_path), 1 << 16, &text).ok());
  Marker m;
  ASSERT_TRUE(ParseMarker(text, &m).ok());
  EXPECT_EQ(m.state, "ok");
  std::string bytes;
  ASSERT_TRUE(ReadFileBounded((dir / t.results_dir / ResultName(1, 5)).string(),
                              kMaxResultBytes, &bytes)
                  .ok());
  std::vector<simcore::IterationRecord> back;
  ASSERT_TRUE(DecodeResult(bytes, 3, 1, 5, 3, &back).ok());
  ExpectSame(Simulate(simcore::Algorithm::kSD, 1.0, 5, 3), back);
  // A task file that does not parse still gets a marker saying why.
  ASSERT_TRUE(WriteFileAtomic((dir / "b1" / "1.task").string(), "{").ok());
  EXPECT_FALSE(
      RunTask(dir.string(), (dir / "b1" / "1.task").string(), nullptr).ok());
  ASSERT_TRUE(
      ReadFileBounded((dir / "b1" / "1.done").string(), 1 << 16, &text).ok());
  ASSERT_TRUE(ParseMarker(text, &m).ok());
  EXPECT_EQ(m.state, "failed");
  std::filesystem::remove_all(dir);
}

TEST(Worker, ATaskFileWrittenBeforeNewtonRunsOnLbfgs) {
  // A Slurm task file whose configuration was written while lbfgs was the
  // default: its TKED records are lbfgs's, bit for bit, not newton's.
  std::ifstream in(STORED_CONFIG_BEFORE_NEWTON);
  std::stringstream config;
  config << in.rdbuf();
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() /
      ("platoonlab-spool-lbfgs-" + std::to_string(getpid()));
  std::filesystem::create_directories(dir / "b1");
  Task t;
  t.server_id = "srv";
  t.study_id = 4;
  t.seed = 42;
  t.config_json = config.str();
  t.results_dir = "srv/s4/results";
  t.chunks = {{8, simcore::Algorithm::kTKED, 8, 0.8, 0, 3, {}}};
  const std::string task_path = (dir / "b1" / "0.task").string();
  ASSERT_TRUE(WriteFileAtomic(task_path, TaskToJson(t)).ok());
  const simcore::Status run = RunTask(dir.string(), task_path, nullptr);
  ASSERT_TRUE(run.ok()) << run.message();
  std::string bytes;
  ASSERT_TRUE(ReadFileBounded((dir / t.results_dir / ResultName(8, 0)).string(),
                              kMaxResultBytes, &bytes)
                  .ok());
  std::vector<simcore::IterationRecord> back;
  ASSERT_TRUE(DecodeResult(bytes, 4, 8, 0, 3, &back).ok());
  simcore::Params lbfgs;
  lbfgs.tked.algorithm = simcore::TkedAlgorithm::kLbfgs;
  ExpectSame(Simulate(simcore::Algorithm::kTKED, 0.8, 0, 3, lbfgs), back);
  // Newton's records differ (at least in the evaluations it counts), so the
  // comparison above could fail.
  simcore::Params newton_params;
  newton_params.tked.algorithm = simcore::TkedAlgorithm::kNewton;
  const auto newton =
      Simulate(simcore::Algorithm::kTKED, 0.8, 0, 3, newton_params);
  int64_t lbfgs_evals = 0, newton_evals = 0;
  for (const auto& r : back) lbfgs_evals += r.solver_evaluations;
  for (const auto& r : newton) newton_evals += r.solver_evaluations;
  EXPECT_NE(lbfgs_evals, newton_evals);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace platoonlab::jobs::spool
