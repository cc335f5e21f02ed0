// The server's identity (migrations/0005_server_identity.sql).
#include "store/study_store.h"

namespace platoonlab::store {

Status StudyStore::ServerId(std::string* out) {
  Statement st;
  Status s =
      db_.Prepare(R"sql(SELECT id FROM server_identity LIMIT 1)sql", &st);
  if (!s.ok()) return s;
  out->clear();
  if (st.Step()) *out = st.Text(0);
  if (!st.status().ok()) return st.status();
  if (out->empty())
    return Status::Corruption("server_identity", "no server id stored");
  return Status::Ok();
}

}  // namespace platoonlab::store
