#include "cli/common.h"

#include <sys/stat.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>

#include "simcore/param_registry.h"

namespace platoonlab::cli {

namespace {

constexpr size_t kMaxLeadProfileBytes = 1 << 20;

std::string Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return std::string(s);
}

bool ParseCsvNumber(const std::string& text, double* out) {
  const char* end = text.data() + text.size();
  auto r = std::from_chars(text.data(), end, *out);
  return !text.empty() && r.ec == std::errc() && r.ptr == end &&
         std::isfinite(*out);
}

}  // namespace

bool ReadLeadProfileCsv(const std::string& path, simcore::Params* params) {
  const std::string option = "--lead-profile";
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    UsageError(option, "cannot read '" + path + "'");
    return false;
  }
  std::string text(kMaxLeadProfileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxLeadProfileBytes) {
    UsageError(option,
               "'" + path + "' is larger than " +
                   std::to_string(kMaxLeadProfileBytes) + " bytes (at most " +
                   std::to_string(simcore::kMaxLeadProfilePoints) + " points)");
    return false;
  }
  std::vector<double> t_s, a_mps2;
  size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string line =
        Trim(std::string_view(text).substr(pos, eol - pos));
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    const size_t comma = line.find(',');
    const std::string at = "line " + std::to_string(line_no) + ": ";
    if (comma == std::string::npos || line.find(',', comma + 1) != line.npos) {
      UsageError(option, at + "'" + line.substr(0, 40) +
                             "' is not two columns t_s,a_mps2");
      return false;
    }
    const std::string t = Trim(line.substr(0, comma));
    const std::string a = Trim(line.substr(comma + 1));
    double tv = 0.0, av = 0.0;
    if (!ParseCsvNumber(t, &tv) || !ParseCsvNumber(a, &av)) {
      if (t_s.empty() && t == "t_s" && a == "a_mps2") continue;  // the header
      UsageError(option, at + "'" + line.substr(0, 40) +
                             "' is not two numbers t_s,a_mps2");
      return false;
    }
    if (t_s.size() >= static_cast<size_t>(simcore::kMaxLeadProfilePoints)) {
      UsageError(option, "more than " +
                             std::to_string(simcore::kMaxLeadProfilePoints) +
                             " points");
      return false;
    }
    t_s.push_back(tv);
    a_mps2.push_back(av);
  }
  if (t_s.empty()) {
    UsageError(option, "'" + path + "' has no points (lines t_s,a_mps2)");
    return false;
  }
  simcore::Status s = simcore::CheckLeadProfile(t_s, a_mps2);
  if (!s.ok()) {
    UsageError(option + " (" + s.field() + ")", s.message());
    return false;
  }
  params->lead.profile_t_s = std::move(t_s);
  params->lead.profile_a_mps2 = std::move(a_mps2);
  return true;
}

bool ApplySets(const Args& args, simcore::Params* params) {
  for (const std::string& kv : args.All("--set")) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) {
      UsageError("--set",
                 "'" + kv + "' is not key=value (keys: platoonlab params)");
      return false;
    }
    simcore::Status s =
        simcore::SetParamFromText(*params, kv.substr(0, eq), kv.substr(eq + 1));
    if (!s.ok()) {
      UsageError("--set " + s.field(), s.message());
      return false;
    }
  }
  if (args.Has("--lead-profile") &&
      !ReadLeadProfileCsv(args.Get("--lead-profile"), params)) {
    return false;
  }
  simcore::Status s = simcore::ValidateParams(*params);
  if (!s.ok()) {
    UsageError(s.field().starts_with("lead_profile") ? "--lead-profile"
                                                     : "--set " + s.field(),
               s.message());
    return false;
  }
  return true;
}

bool WriteOutput(const std::string& path, const std::string& text,
                 const std::string& option) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return static_cast<bool>(std::cout);
  }
  // A device, pipe, symbolic link or other special file (/dev/null,
  // /dev/stdout) is written in place, never renamed over; a regular file is
  // replaced atomically (write aside, then rename), so a reader never sees half
  // a document.
  struct stat st;
  if (lstat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    out.flush();
    if (!out) {
      std::cerr << "platoonlab: " << option << ": cannot write '" << path
                << "'\n";
      return false;
    }
    return true;
  }
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << text;
    if (!out) {
      std::cerr << "platoonlab: " << option << ": cannot write '" << path
                << "'\n";
      return false;
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::cerr << "platoonlab: " << option << ": cannot write '" << path
              << "'\n";
    return false;
  }
  return true;
}

}  // namespace platoonlab::cli
