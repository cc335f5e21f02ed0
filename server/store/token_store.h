// API tokens: created with `platoonlab token create`, stored as their SHA-256
// only.
#ifndef PLATOONLAB_STORE_TOKEN_STORE_H_
#define PLATOONLAB_STORE_TOKEN_STORE_H_

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "store/sqlite.h"

namespace platoonlab::store {

struct TokenRow {
  int64_t id = 0;
  std::string user;
  bool admin = false;
  std::string created_at;
  std::optional<std::string> revoked_at;
};

// A new random token ("plt_" + 64 hex digits from the kernel's random source).
Status NewTokenText(std::string* token);

// Stores the hash of `token` for `user`.
Status CreateToken(Connection& db, const std::string& user, bool admin,
                   const std::string& token, const std::string& now,
                   int64_t* id);
Status ListTokens(Connection& db, std::vector<TokenRow>* out);
// Marks token `id` revoked; `found` false when there is no such active token.
Status RevokeToken(Connection& db, int64_t id, const std::string& now,
                   bool* found);
// The active token whose hash matches, if any.
Status FindToken(Connection& db, std::string_view token,
                 std::optional<TokenRow>* out);

}  // namespace platoonlab::store

#endif  // PLATOONLAB_STORE_TOKEN_STORE_H_
