#include "store/token_store.h"

#include <cstdio>
#include <fstream>

#include "study/sha256.h"

namespace platoonlab::store {

Status NewTokenText(std::string* token) {
  std::ifstream random("/dev/urandom", std::ios::binary);
  unsigned char bytes[32];
  if (!random.read(reinterpret_cast<char*>(bytes), sizeof bytes)) {
    return Status::IoError("token", "cannot read /dev/urandom");
  }
  static constexpr char kHex[] = "0123456789abcdef";
  *token = "plt_";
  for (unsigned char b : bytes) {
    *token += kHex[b >> 4];
    *token += kHex[b & 15];
  }
  return Status::Ok();
}

Status CreateToken(Connection& db, const std::string& user, bool admin,
                   const std::string& token, const std::string& now,
                   int64_t* id) {
  Statement st;
  Status s = db.Prepare(
      R"sql(INSERT INTO tokens (user, sha256_hex, admin, created_at)
            VALUES (?1, ?2, ?3, ?4))sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(user))
      .Bind(2, std::string_view(study::Sha256Hex(token)));
  st.Bind(3, int64_t{admin ? 1 : 0}).Bind(4, std::string_view(now));
  s = st.Run();
  if (!s.ok()) return s;
  *id = db.LastInsertId();
  return Status::Ok();
}

namespace {

// Columns id, user, admin, created_at (0..3) of a tokens row.
TokenRow ReadToken(const Statement& st) {
  TokenRow r;
  r.id = st.Int(0);
  r.user = st.Text(1);
  r.admin = st.Int(2) != 0;
  r.created_at = st.Text(3);
  return r;
}

}  // namespace

Status ListTokens(Connection& db, std::vector<TokenRow>* out) {
  Statement st;
  Status s = db.Prepare(
      "SELECT id, user, admin, created_at, revoked_at FROM tokens ORDER BY id",
      &st);
  if (!s.ok()) return s;
  out->clear();
  while (st.Step()) {
    TokenRow r = ReadToken(st);
    if (!st.IsNull(4)) r.revoked_at = st.Text(4);
    out->push_back(std::move(r));
  }
  return st.status();
}

Status RevokeToken(Connection& db, int64_t id, const std::string& now,
                   bool* found) {
  Statement st;
  Status s = db.Prepare(
      "UPDATE tokens SET revoked_at = ?2 WHERE id = ?1 AND revoked_at IS NULL",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, id).Bind(2, std::string_view(now));
  s = st.Run();
  *found = s.ok() && db.Changes() > 0;
  return s;
}

Status FindToken(Connection& db, std::string_view token,
                 std::optional<TokenRow>* out) {
  Statement st;
  Status s = db.Prepare(
      R"sql(SELECT id, user, admin, created_at FROM tokens
            WHERE sha256_hex = ?1 AND revoked_at IS NULL)sql",
      &st);
  if (!s.ok()) return s;
  st.Bind(1, std::string_view(study::Sha256Hex(token)));
  out->reset();
  while (st.Step()) *out = ReadToken(st);
  return st.status();
}

}  // namespace platoonlab::store
