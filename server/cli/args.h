// Command-line options: "--name value" or "--name=value", repeatable ones
// collected in order; anything else is an error naming the option.
#ifndef PLATOONLAB_CLI_ARGS_H_
#define PLATOONLAB_CLI_ARGS_H_

#include <map>
#include <set>
#include <string>
#include <vector>

namespace platoonlab::cli {

class Args {
 public:
  // `flags` take no value; `repeatable` may be given several times.
  Args(std::set<std::string> with_value, std::set<std::string> flags,
       std::set<std::string> repeatable = {});
  // False with error() set on an unknown option or a missing value.
  bool Parse(int argc, char** argv, int first);

  bool Has(const std::string& name) const { return values_.count(name) > 0; }
  std::string Get(const std::string& name,
                  const std::string& fallback = "") const;
  const std::vector<std::string>& All(const std::string& name) const;
  const std::string& error() const { return error_; }

 private:
  std::set<std::string> with_value_, flags_, repeatable_;
  std::map<std::string, std::vector<std::string>> values_;
  std::string error_;
};

// Exit codes.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

// Prints "platoonlab: <field>: <message>" to stderr and returns kExitUsage.
int UsageError(const std::string& field, const std::string& message);

// Whole-number option with range check; false (message printed) when bad.
bool ParseIntOption(const Args& args, const std::string& name, long long lo,
                    long long hi, long long* out);

}  // namespace platoonlab::cli

#endif  // PLATOONLAB_CLI_ARGS_H_
