#include "store/writer.h"

#include <vector>

#include "store/migrations.h"

namespace platoonlab::store {
namespace {

constexpr size_t kMaxBatch = 256;

}  // namespace

Status Writer::Open(const std::string& path, std::unique_ptr<Writer>* out) {
  Connection db;
  Status s = Connection::Open(path, /*create=*/true, &db);
  if (!s.ok()) return s;
  s = Migrate(db);
  if (!s.ok()) return s;
  std::unique_ptr<Writer> w(new Writer(std::move(db)));
  w->thread_ = std::thread([p = w.get()] { p->Loop(); });
  *out = std::move(w);
  return Status::Ok();
}

Writer::~Writer() { Stop(); }

void Writer::Submit(Op op, Done done) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!stopping_) {
      queue_.push_back({std::move(op), std::move(done)});
      cv_.notify_one();
      return;
    }
  }
  if (done) done(Status::Cancelled("db", "the server is shutting down"));
}

Status Writer::Run(Op op) {
  std::mutex m;
  std::condition_variable cv;
  bool finished = false;
  Status result;
  Submit(std::move(op), [&](const Status& s) {
    std::lock_guard<std::mutex> lock(m);
    result = s;
    finished = true;
    cv.notify_one();
  });
  std::unique_lock<std::mutex> lock(m);
  cv.wait(lock, [&] { return finished; });
  return result;
}

void Writer::Stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
    cv_.notify_one();
  }
  if (thread_.joinable()) thread_.join();
}

void Writer::Loop() {
  Connection& db = store_.connection();
  for (;;) {
    std::vector<Item> batch;
    {
      std::unique_lock<std::mutex> lock(mu_);
      cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      while (!queue_.empty() && batch.size() < kMaxBatch) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
      }
    }
    std::vector<Status> results(batch.size());
    Transaction tx(db);
    Status s = tx.Begin();
    if (s.ok()) {
      for (size_t i = 0; i < batch.size(); ++i) {
        s = db.Exec("SAVEPOINT op");
        if (!s.ok()) break;
        results[i] = batch[i].op(store_);
        if (!results[i].ok()) (void)db.Exec("ROLLBACK TO op");
        s = db.Exec("RELEASE op");
        if (!s.ok()) break;
      }
      if (s.ok()) s = tx.Commit();
    }
    if (!s.ok()) {
      for (Status& r : results) r = s;  // nothing of this batch is stored
    }
    batches_.fetch_add(1);
    ops_.fetch_add(batch.size());
    for (size_t i = 0; i < batch.size(); ++i) {
      if (batch[i].done) batch[i].done(results[i]);
    }
  }
}

Status ReadPool::With(const std::function<Status(StudyStore&)>& fn) {
  std::unique_ptr<StudyStore> store;
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (!free_.empty()) {
      store = std::move(free_.back());
      free_.pop_back();
    }
  }
  if (!store) {
    Connection db;
    Status s = Connection::Open(path_, /*create=*/false, &db);
    if (!s.ok()) return s;
    s = db.Exec("PRAGMA query_only = ON");
    if (!s.ok()) return s;
    store = std::make_unique<StudyStore>(std::move(db));
  }
  Status s = store->connection().Exec("BEGIN");
  if (s.ok()) {
    s = fn(*store);
    Status end = store->connection().Exec(s.ok() ? "COMMIT" : "ROLLBACK");
    if (s.ok()) s = end;
  }
  std::lock_guard<std::mutex> lock(mu_);
  free_.push_back(std::move(store));
  return s;
}

}  // namespace platoonlab::store
