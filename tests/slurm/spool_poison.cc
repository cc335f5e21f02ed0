// Writes a result file that is well formed and checksummed but whose values
// the simulation could not have written, for tests/slurm/slurm_test.sh:
//   spool_poison OUT STUDY POINT FIRST COUNT MPR SEED POISON
// The records are SD's at MPR, default parameters; POISON is nan-energy (the
// first iteration with a crash gets a NaN energy loss) or duplicate-crash (its
// first crash row twice, the crash count raised to match).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "jobs/spool.h"
#include "simcore/simulation.h"

int main(int argc, char** argv) {
  using namespace platoonlab;
  if (argc != 9) {
    std::fprintf(stderr,
                 "usage: spool_poison OUT STUDY POINT FIRST COUNT MPR SEED "
                 "nan-energy|duplicate-crash\n");
    return 2;
  }
  const std::string out = argv[1], poison = argv[8];
  const int64_t study = std::atoll(argv[2]), first = std::atoll(argv[4]),
                count = std::atoll(argv[5]);
  const int point = std::atoi(argv[3]);
  const double mpr = std::atof(argv[6]);
  const uint64_t seed = std::strtoull(argv[7], nullptr, 10);
  simcore::Params params;
  simcore::Simulator sim(params);
  std::vector<simcore::IterationRecord> records(static_cast<size_t>(count));
  for (int64_t i = 0; i < count; ++i)
    sim.Run(simcore::Algorithm::kSD, mpr, seed,
            static_cast<uint64_t>(first + i), &records[static_cast<size_t>(i)]);
  bool done = false;
  for (simcore::IterationRecord& r : records) {
    if (done || r.crash_records.empty()) continue;
    if (poison == "nan-energy") {
      r.energy_loss_j = std::nan("");
    } else if (poison == "duplicate-crash") {
      r.crash_records.push_back(r.crash_records.front());
      ++r.crashes;
      r.energy_loss_j += r.crash_records.front().energy_loss_j;
    } else {
      std::fprintf(stderr, "spool_poison: unknown poison '%s'\n",
                   poison.c_str());
      return 2;
    }
    done = true;
  }
  if (!done) {
    std::fprintf(stderr, "spool_poison: no iteration with a crash\n");
    return 1;
  }
  const simcore::Status s = jobs::spool::WriteFileAtomic(
      out, jobs::spool::EncodeResult(study, point, first, records));
  if (!s.ok()) {
    std::fprintf(stderr, "spool_poison: %s\n", s.ToString().c_str());
    return 1;
  }
  return 0;
}
