// platoonlab quota set|show: an admin's per-owner overrides of serve's
// stored-data quotas (--max-stored-studies-per-owner,
// --max-stored-mib-per-owner), read by a running server at each submission.
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "store/migrations.h"
#include "store/study_store.h"
#include "study/clock.h"

namespace platoonlab::cli {
namespace {

std::string Shown(const std::optional<int64_t>& v, int shift) {
  return v ? std::to_string(*v >> shift) : std::string("server's");
}

}  // namespace

int QuotaCommand(int argc, char** argv) {
  const std::string sub = argc > 2 ? argv[2] : "";
  if (sub != "set" && sub != "show") {
    return UsageError("quota",
                      "expected set or show: quota set --db FILE --user NAME "
                      "[--studies N] [--mib M] | quota show --db FILE "
                      "[--user NAME]");
  }
  Args args({"--db", "--user", "--studies", "--mib"}, {});
  if (!args.Parse(argc, argv, 3))
    return UsageError("quota " + sub, args.error());
  if (!args.Has("--db"))
    return UsageError("--db", "is required (the server's SQLite file)");
  if (sub == "set" && args.Get("--user").empty())
    return UsageError("--user", "is required (the owner the quota is for)");
  if (sub == "set" && !args.Has("--studies") && !args.Has("--mib")) {
    return UsageError("quota set",
                      "give --studies N, --mib M or both (the owner's "
                      "stored studies and MiB)");
  }
  if (sub == "show" && (args.Has("--studies") || args.Has("--mib")))
    return UsageError("quota show", "takes --db and --user only");
  long long studies = 0, mib = 0;
  if (!ParseIntOption(args, "--studies", 0, 1'000'000'000, &studies) ||
      !ParseIntOption(args, "--mib", 0, 1ll << 30, &mib)) {
    return kExitUsage;
  }
  store::Connection db;
  simcore::Status s = store::Connection::Open(args.Get("--db"), true, &db);
  if (s.ok()) s = store::Migrate(db);
  if (!s.ok()) {
    std::cerr << "platoonlab: --db " << args.Get("--db") << ": " << s.message()
              << "\n";
    return kExitFailure;
  }
  store::StudyStore st(std::move(db));
  const std::string user = args.Get("--user");

  if (sub == "set") {
    std::optional<store::OwnerQuota> old;
    s = st.GetOwnerQuota(user, &old);
    store::OwnerQuota q = old.value_or(store::OwnerQuota());
    q.owner = user;
    if (args.Has("--studies")) q.max_studies = studies;
    if (args.Has("--mib")) q.max_bytes = static_cast<int64_t>(mib) << 20;
    q.updated_at = study::NowUtc();
    if (s.ok()) s = st.SetOwnerQuota(q);
    if (!s.ok()) {
      std::cerr << "platoonlab: quota set: " << s.message() << "\n";
      return kExitFailure;
    }
    std::cout << "platoonlab: quota of " << user << ": "
              << Shown(q.max_studies, 0) << " stored studies, "
              << Shown(q.max_bytes, 20) << " MiB\n";
    return kExitOk;
  }
  std::vector<store::OwnerQuota> rows;
  if (user.empty()) {
    s = st.ListOwnerQuotas(&rows);
  } else {
    std::optional<store::OwnerQuota> one;
    s = st.GetOwnerQuota(user, &one);
    rows.push_back(one.value_or(store::OwnerQuota{user, {}, {}, "-"}));
  }
  if (!s.ok()) {
    std::cerr << "platoonlab: quota show: " << s.message() << "\n";
    return kExitFailure;
  }
  std::cout << "user\tmax_studies\tmax_mib\tstored_studies\tstored_bytes\t"
               "updated\n";
  for (const store::OwnerQuota& q : rows) {
    store::StoredUse use;
    s = st.StoredUseOf(q.owner, &use);
    if (!s.ok()) {
      std::cerr << "platoonlab: quota show: " << s.message() << "\n";
      return kExitFailure;
    }
    std::cout << q.owner << "\t" << Shown(q.max_studies, 0) << "\t"
              << Shown(q.max_bytes, 20) << "\t" << use.studies << "\t"
              << use.bytes << "\t" << q.updated_at << "\n";
  }
  return kExitOk;
}

}  // namespace platoonlab::cli
