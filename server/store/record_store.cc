#include "store/record_store.h"

#include <cmath>

#include "store/migrations.h"

namespace platoonlab::store {

using simcore::IterationRecord;

Status RecordStore::Open(const std::string& path, RecordStore* out) {
  Status s = Connection::Open(path, /*create=*/true, &out->db_);
  if (!s.ok()) return s;
  s = Migrate(out->db_);
  if (!s.ok()) return s;
  return out->PrepareStatements();
}

Status RecordStore::PrepareStatements() {
  Status s = db_.Prepare(
      "INSERT OR REPLACE INTO iterations (study_id, algorithm, mpr_index, iteration, mpr, "
      "stream_seed, layout, crashes, energy_loss_j, min_gap_m, min_ttc_s, steps, contacts, "
      "solver_solves, solver_fallbacks, solver_evaluations) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)",
      &insert_iteration_);
  if (!s.ok()) return s;
  return db_.Prepare(
      "INSERT OR REPLACE INTO crashes (study_id, algorithm, mpr_index, iteration, car, "
      "time_s, impact_speed_mps, energy_loss_j, striker_type, struck_type) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10)",
      &insert_crash_);
}

Status RecordStore::CreateStudy(const NewStudy& st, int64_t* id) {
  Statement ins;
  Status s = db_.Prepare(
      "INSERT INTO studies (name, owner, status, seed, algorithms_json, mprs_json, "
      "iterations, config_json, created_at) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)",
      &ins);
  if (!s.ok()) return s;
  ins.Bind(1, st.name).Bind(2, st.owner).Bind(3, st.status).Bind(4, st.seed);
  ins.Bind(5, st.algorithms_json).Bind(6, st.mprs_json).Bind(7, st.iterations);
  ins.Bind(8, st.config_json).Bind(9, st.created_at);
  s = ins.Run();
  if (!s.ok()) return s;
  *id = db_.LastInsertId();
  return Status::Ok();
}

Status RecordStore::WriteRecords(int64_t study_id, simcore::Algorithm algorithm,
                                 int mpr_index, double mpr,
                                 std::span<const IterationRecord> records) {
  const std::string_view alg = simcore::AlgorithmName(algorithm);
  Transaction tx(db_);
  Status s = tx.Begin();
  if (!s.ok()) return s;
  for (const IterationRecord& r : records) {
    const int64_t it = static_cast<int64_t>(r.iteration);
    Statement& q = insert_iteration_;
    q.Bind(1, study_id).Bind(2, alg).Bind(3, int64_t{mpr_index}).Bind(4, it).Bind(5, mpr);
    q.Bind(6, r.stream_seed).Bind(7, r.layout).Bind(8, int64_t{r.crashes});
    q.Bind(9, r.energy_loss_j).Bind(10, r.min_gap_m);
    q.Bind(11, std::isfinite(r.min_ttc_s) ? std::optional<double>(r.min_ttc_s) : std::nullopt);
    q.Bind(12, int64_t{r.steps}).Bind(13, int64_t{r.contacts});
    q.Bind(14, int64_t{r.solver_solves}).Bind(15, int64_t{r.solver_fallbacks});
    q.Bind(16, r.solver_evaluations);
    s = q.Run();
    if (!s.ok()) return s;
    for (const simcore::CrashRecord& c : r.crash_records) {
      Statement& cq = insert_crash_;
      cq.Bind(1, study_id).Bind(2, alg).Bind(3, int64_t{mpr_index}).Bind(4, it);
      cq.Bind(5, int64_t{c.car}).Bind(6, c.time_s).Bind(7, c.impact_speed_mps);
      cq.Bind(8, c.energy_loss_j).Bind(9, simcore::VehicleTypeName(c.striker_type));
      cq.Bind(10, simcore::VehicleTypeName(c.struck_type));
      s = cq.Run();
      if (!s.ok()) return s;
    }
  }
  return tx.Commit();
}

Status RecordStore::SetStatus(int64_t study_id, const std::string& status,
                              const std::string& finished_at, int64_t iterations_done) {
  Statement q;
  Status s = db_.Prepare(
      "UPDATE studies SET status = ?2, finished_at = ?3, iterations_done = ?4 WHERE id = ?1",
      &q);
  if (!s.ok()) return s;
  q.Bind(1, study_id).Bind(2, status).Bind(3, finished_at).Bind(4, iterations_done);
  return q.Run();
}

}  // namespace platoonlab::store
