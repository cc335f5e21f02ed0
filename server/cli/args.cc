#include "cli/args.h"

#include <charconv>
#include <iostream>

namespace platoonlab::cli {

Args::Args(std::set<std::string> with_value, std::set<std::string> flags,
           std::set<std::string> repeatable)
    : with_value_(std::move(with_value)),
      flags_(std::move(flags)),
      repeatable_(std::move(repeatable)) {}

bool Args::Parse(int argc, char** argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) {
      error_ = "unexpected argument '" + arg + "'";
      return false;
    }
    std::string name = arg, value;
    bool inline_value = false;
    if (auto eq = arg.find('='); eq != std::string::npos) {
      name = arg.substr(0, eq);
      value = arg.substr(eq + 1);
      inline_value = true;
    }
    if (flags_.count(name)) {
      if (inline_value) {
        error_ = name + " takes no value";
        return false;
      }
      values_[name].push_back("");
      continue;
    }
    if (!with_value_.count(name)) {
      error_ = "unknown option '" + name + "'";
      return false;
    }
    if (!inline_value) {
      if (i + 1 >= argc) {
        error_ = name + " needs a value";
        return false;
      }
      value = argv[++i];
    }
    if (values_.count(name) && !repeatable_.count(name)) {
      error_ = name + " is given twice";
      return false;
    }
    values_[name].push_back(value);
  }
  return true;
}

std::string Args::Get(const std::string& name,
                      const std::string& fallback) const {
  auto it = values_.find(name);
  return it == values_.end() ? fallback : it->second.back();
}

const std::vector<std::string>& Args::All(const std::string& name) const {
  static const std::vector<std::string> kNone;
  auto it = values_.find(name);
  return it == values_.end() ? kNone : it->second;
}

int UsageError(const std::string& field, const std::string& message) {
  std::cerr << "platoonlab: " << field << ": " << message << "\n";
  return kExitUsage;
}

bool ParseIntOption(const Args& args, const std::string& name, long long lo,
                    long long hi, long long* out) {
  if (!args.Has(name)) return true;
  const std::string text = args.Get(name);
  long long v = 0;
  auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() ||
      r.ptr != text.data() + text.size() || v < lo || v > hi) {
    UsageError(name, "'" + text +
                         "' is not a whole number in the valid range [" +
                         std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return false;
  }
  *out = v;
  return true;
}

}  // namespace platoonlab::cli
