// Claims: the platoonlab.claims/1 document of a successful study, stored once
// (migrations/0004_claims.sql) and read back as text.
#include <map>
#include <tuple>
#include <utility>

#include "simcore/format.h"
#include "store/stored_bytes.h"
#include "store/study_store.h"

namespace platoonlab::store {

Status StudyStore::GetClaims(int64_t study_id,
                             std::optional<std::string>* document) {
  Statement st;
  Status s =
      db_.Prepare("SELECT document FROM claims WHERE study_id = ?1", &st);
  if (!s.ok()) return s;
  st.Bind(1, study_id);
  document->reset();
  return Drain(st, [&](const Statement& row) { *document = row.Text(0); });
}

Status StudyStore::ReadClaimsInput(const study::StudyPlan& plan,
                                   study::ClaimsInput* out,
                                   const std::atomic<bool>* stop) {
  *out = study::ClaimsInput();
  out->cars = plan.params.platoon.n_vehicles;
  // The claims are the paper's design's: a sweep study is not that design
  // (every claim not_covered), whatever its points.
  if (!plan.sweep.empty()) return Status::Ok();
  // Points in the plan's order (algorithm-major); rows come in key order.
  std::map<std::pair<std::string, int64_t>, size_t> index;
  for (int p = 0; p < plan.points(); ++p) {
    study::PointRecords pr;
    pr.algorithm = std::string(simcore::AlgorithmName(plan.algorithm_of(p)));
    pr.mpr = plan.mpr_of(plan.mpr_index_of(p));
    pr.iterations.reserve(static_cast<size_t>(plan.iterations));
    index[{pr.algorithm, plan.mpr_index_of(p)}] = out->points.size();
    out->points.push_back(std::move(pr));
  }
  Statement it, cr;
  Status s = db_.Prepare(
      R"sql(SELECT algorithm, mpr_index, iteration, crashes, energy_loss_j
            FROM iterations WHERE study_id = ?1
            ORDER BY algorithm, mpr_index, iteration)sql",
      &it);
  if (!s.ok()) return s;
  s = db_.Prepare(
      R"sql(SELECT algorithm, mpr_index, iteration, car, energy_loss_j
            FROM crashes WHERE study_id = ?1
            ORDER BY algorithm, mpr_index, iteration, time_s, car)sql",
      &cr);
  if (!s.ok()) return s;
  it.Bind(1, plan.id);
  cr.Bind(1, plan.id);
  auto corrupt = [&](const std::string& what) {
    return Status::FromCode(Status::Code::kCorruption, "claims",
                            "study " + std::to_string(plan.id) + ": " + what);
  };
  // Merge the two ordered streams: a crash belongs to the iteration of equal
  // key.
  bool have_crash = cr.Step();
  for (int64_t rows = 1; it.Step(); ++rows) {
    if (stop && rows % 4096 == 1 && stop->load()) {
      return Status::FromCode(
          Status::Code::kCancelled, "claims",
          "stopped while reading study " + std::to_string(plan.id));
    }
    const std::string alg = it.Text(0);
    const int64_t mpr_index = it.Int(1), iteration = it.Int(2);
    auto found = index.find({alg, mpr_index});
    if (found == index.end()) {
      return corrupt("records of " + alg + " at MPR index " +
                     std::to_string(mpr_index) + " that the study lacks");
    }
    auto& point = out->points[found->second];
    if (iteration != static_cast<int64_t>(point.iterations.size())) {
      return corrupt(alg + " at MPR index " + std::to_string(mpr_index) +
                     " has iteration " + std::to_string(iteration) + " where " +
                     std::to_string(point.iterations.size()) + " was due");
    }
    study::IterationOutcome& o = point.iterations.emplace_back();
    o.crashes = static_cast<int>(it.Int(3));
    o.energy_loss_j = it.Real(4);
    const auto key = std::make_tuple(alg, mpr_index, iteration);
    while (have_crash &&
           std::make_tuple(cr.Text(0), cr.Int(1), cr.Int(2)) < key) {
      have_crash = cr.Step();  // a crash without its iteration row: skipped
    }
    while (have_crash &&
           std::make_tuple(cr.Text(0), cr.Int(1), cr.Int(2)) == key) {
      o.crashes_list.push_back({static_cast<int>(cr.Int(3)), cr.Real(4)});
      have_crash = cr.Step();
    }
  }
  if (!it.status().ok()) return it.status();
  if (!cr.status().ok()) return cr.status();
  for (const study::PointRecords& p : out->points) {
    if (static_cast<int64_t>(p.iterations.size()) != plan.iterations) {
      return corrupt(p.algorithm + " at MPR " + simcore::FormatNumber(p.mpr) +
                     " has " + std::to_string(p.iterations.size()) + " of " +
                     std::to_string(plan.iterations) + " iterations");
    }
  }
  return Status::Ok();
}

Status StudyStore::StudiesWithoutClaims(std::vector<int64_t>* out) {
  Statement st;
  Status s = db_.Prepare(
      R"sql(SELECT id FROM studies
            WHERE status = 'successful'
              AND NOT EXISTS (SELECT 1 FROM claims WHERE study_id = id)
            ORDER BY id)sql",
      &st);
  if (!s.ok()) return s;
  out->clear();
  return Drain(st, [&](const Statement& row) { out->push_back(row.Int(0)); });
}

Status StudyStore::PutClaims(int64_t study_id, const std::string& document,
                             const std::string& now, bool* stored) {
  Status s;
  Statement* st = Cached(
      R"sql(INSERT OR REPLACE INTO claims (study_id, document, computed_at)
            SELECT ?1, ?2, ?3 FROM studies
            WHERE id = ?1 AND status = 'successful')sql",
      &s);
  if (!st) return s;
  st->Bind(1, study_id)
      .Bind(2, std::string_view(document))
      .Bind(3, std::string_view(now));
  s = st->Run();
  if (!s.ok()) return s;
  *stored = db_.Changes() > 0;
  if (!*stored) return Status::Ok();
  Statement* bytes = Cached(
      "UPDATE studies SET stored_bytes = stored_bytes + ?2 WHERE id = ?1", &s);
  if (!bytes) return s;
  bytes->Bind(1, study_id).Bind(2, ClaimsRowBytes(document, now));
  return bytes->Run();
}

}  // namespace platoonlab::store
