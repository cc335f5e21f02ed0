#include "jobs/local_runner.h"

#include <algorithm>
#include <atomic>
#include <future>
#include <memory>
#include <thread>

#include "jobs/chunk.h"
#include "simcore/simulation.h"
#include "study/sweep.h"

namespace platoonlab::jobs {

using simcore::IterationRecord;

void RunChunk(const simcore::Params& params, simcore::Algorithm algorithm,
              double mpr, int64_t seed, uint64_t first, uint64_t count,
              std::vector<IterationRecord>* out) {
  simcore::Simulator sim(params);
  out->resize(count);
  sim.RunBatch(algorithm, mpr, static_cast<uint64_t>(seed), first, count,
               out->data());
}

Status RunStudyLocally(const study::StudySpec& spec,
                       const LocalRunOptions& options,
                       std::vector<simcore::SummaryPoint>* points) {
  const int threads = std::max(1, options.threads);
  const uint64_t n = static_cast<uint64_t>(spec.iterations);
  // A window bounds memory: at most this many records are held at once.
  const uint64_t window = static_cast<uint64_t>(std::max(1, options.window));
  const int64_t total = study::IterationsTotal(spec);
  int64_t done = 0;

  std::vector<std::unique_ptr<simcore::Simulator>> sims;
  for (int t = 0; t < threads; ++t) {
    sims.push_back(std::make_unique<simcore::Simulator>(spec.params));
  }
  // Two buffers: the sink writes one window while the threads compute the next.
  std::vector<IterationRecord> buffers[2];
  buffers[0].resize(std::min(window, n));
  if (options.sink) buffers[1].resize(std::min(window, n));
  int current = 0;
  std::future<Status> pending;
  auto wait_pending = [&]() -> Status {
    return pending.valid() ? pending.get() : Status::Ok();
  };
  points->clear();

  // The grid of one algorithm: sweep points (outer) x MPRs; grid index g is
  // the stored mpr_index (= the MPR's index without a sweep).
  const size_t n_mprs = spec.mprs.size();
  const size_t grid = n_mprs * static_cast<size_t>(SweepPoints(spec.sweep));
  int64_t sims_sweep_index = 0;  // the sims are built with spec.params
  if (!spec.sweep.empty()) sims_sweep_index = -1;
  for (size_t a = 0; a < spec.algorithms.size(); ++a) {
    const simcore::Algorithm algorithm = spec.algorithms[a];
    const uint64_t chunk = static_cast<uint64_t>(
        options.chunk_size > 0 ? options.chunk_size : ChunkSizeFor(algorithm));
    for (size_t g = 0; g < grid; ++g) {
      const size_t m = g % n_mprs;
      const int64_t sweep_index = static_cast<int64_t>(g / n_mprs);
      const double mpr = spec.mprs[m];
      const simcore::Params params =
          spec.sweep.empty()
              ? spec.params
              : study::ParamsAtSweepPoint(spec.params, spec.sweep, sweep_index);
      if (sweep_index != sims_sweep_index) {
        for (auto& sim : sims)
          sim = std::make_unique<simcore::Simulator>(params);
        sims_sweep_index = sweep_index;
      }
      const LocalPoint point{static_cast<int>(a * grid + g), algorithm,
                             static_cast<int>(g), mpr};
      simcore::PointAggregator agg(params, algorithm, mpr);
      for (uint64_t start = 0; start < n; start += window) {
        const uint64_t len = std::min(window, n - start);
        std::vector<IterationRecord>& records = buffers[current];
        const uint64_t chunks = (len + chunk - 1) / chunk;
        std::atomic<uint64_t> next{0};
        auto work = [&](simcore::Simulator* sim) {
          for (uint64_t c; (c = next.fetch_add(1)) < chunks;) {
            const uint64_t lo = c * chunk, hi = std::min(len, lo + chunk);
            sim->RunBatch(algorithm, mpr, static_cast<uint64_t>(spec.seed),
                          start + lo, hi - lo, &records[lo]);
          }
        };
        if (threads == 1 || chunks == 1) {
          work(sims[0].get());
        } else {
          std::vector<std::thread> pool;
          for (int t = 1; t < threads; ++t)
            pool.emplace_back(work, sims[t].get());
          work(sims[0].get());
          for (auto& th : pool) th.join();
        }
        for (uint64_t i = 0; i < len; ++i) agg.Add(records[i]);
        if (options.sink) {
          Status s = wait_pending();
          if (!s.ok()) return s;
          pending =
              std::async(std::launch::async, [&options, &records, point, len] {
                return options.sink(point, std::span<const IterationRecord>(
                                               records.data(), len));
              });
          current ^= 1;
        }
        done += static_cast<int64_t>(len);
        if (options.progress) options.progress(done, total);
      }
      points->push_back(agg.Finish());
    }
  }
  return wait_pending();
}

}  // namespace platoonlab::jobs
