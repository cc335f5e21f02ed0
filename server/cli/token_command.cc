// platoonlab token create|list|revoke: API tokens of a shared lab server.
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "store/migrations.h"
#include "store/token_store.h"
#include "study/clock.h"

namespace platoonlab::cli {
namespace {

bool OpenDb(const std::string& path, store::Connection* db) {
  simcore::Status s = store::Connection::Open(path, /*create=*/true, db);
  if (s.ok()) s = store::Migrate(*db);
  if (!s.ok()) {
    std::cerr << "platoonlab: --db " << path << ": " << s.message() << "\n";
    return false;
  }
  return true;
}

bool ValidUser(const std::string& user) {
  if (user.empty() || user.size() > 64) return false;
  for (unsigned char c : user) {
    if (!std::isalnum(c) && c != '.' && c != '_' && c != '-' && c != '@')
      return false;
  }
  return true;
}

}  // namespace

int TokenCommand(int argc, char** argv) {
  const std::string sub = argc > 2 ? argv[2] : "";
  if (sub != "create" && sub != "list" && sub != "revoke") {
    return UsageError(
        "token",
        "expected create, list or revoke: token create --db FILE --user "
        "NAME [--admin] | token list --db FILE | token revoke --db FILE "
        "--id N");
  }
  Args args({"--db", "--user", "--id"}, {"--admin"});
  if (!args.Parse(argc, argv, 3))
    return UsageError("token " + sub, args.error());
  if (!args.Has("--db"))
    return UsageError("--db", "is required (the server's SQLite file)");
  store::Connection db;
  if (!OpenDb(args.Get("--db"), &db)) return kExitFailure;
  const std::string now = study::NowUtc();

  if (sub == "create") {
    const std::string user = args.Get("--user");
    if (!ValidUser(user)) {
      return UsageError("--user",
                        "'" + user + "' is not 1 to 64 of A-Z a-z 0-9 . _ - @");
    }
    std::string token;
    int64_t id = 0;
    simcore::Status s = store::NewTokenText(&token);
    if (s.ok())
      s = store::CreateToken(db, user, args.Has("--admin"), token, now, &id);
    if (!s.ok()) {
      std::cerr << "platoonlab: token create: " << s.message() << "\n";
      return kExitFailure;
    }
    std::cout << "platoonlab: token " << id << " for " << user
              << (args.Has("--admin") ? " (admin)" : "")
              << "; it is shown only now (the database keeps its SHA-256):\n"
              << token << "\n";
    return kExitOk;
  }
  if (sub == "list") {
    std::vector<store::TokenRow> rows;
    simcore::Status s = store::ListTokens(db, &rows);
    if (!s.ok()) {
      std::cerr << "platoonlab: token list: " << s.message() << "\n";
      return kExitFailure;
    }
    std::cout << "id\tuser\tadmin\tcreated\trevoked\n";
    for (const auto& r : rows) {
      std::cout << r.id << "\t" << r.user << "\t" << (r.admin ? "yes" : "no")
                << "\t" << r.created_at << "\t" << r.revoked_at.value_or("-")
                << "\n";
    }
    return kExitOk;
  }
  long long id = 0;
  if (!args.Has("--id"))
    return UsageError("--id", "is required (see token list)");
  if (!ParseIntOption(args, "--id", 1, INT64_MAX, &id)) return kExitUsage;
  bool found = false;
  simcore::Status s = store::RevokeToken(db, id, now, &found);
  if (!s.ok()) {
    std::cerr << "platoonlab: token revoke: " << s.message() << "\n";
    return kExitFailure;
  }
  if (!found) {
    std::cerr << "platoonlab: --id: no active token " << id << "\n";
    return kExitFailure;
  }
  std::cout << "platoonlab: token " << id << " revoked\n";
  return kExitOk;
}

}  // namespace platoonlab::cli
