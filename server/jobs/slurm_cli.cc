#include "jobs/slurm_cli.h"

#include <cctype>
#include <cstdlib>

namespace platoonlab::jobs {

std::string ShellQuote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

std::string Trim(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    s.pop_back();
  size_t i = 0;
  while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
  return s.substr(i);
}

bool ParseAccountMap(const std::string& text,
                     std::map<std::string, std::string>* out,
                     std::string* error) {
  out->clear();
  if (text.empty()) return true;
  if (text.find('=') == std::string::npos) {
    (*out)["*"] = text;
    return true;
  }
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    const std::string item = text.substr(start, end - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      *error = "'" + item +
               "' is not OWNER=ACCOUNT (use ACCOUNT alone, or "
               "owner=account,...,*=account)";
      return false;
    }
    (*out)[item.substr(0, eq)] = item.substr(eq + 1);
    start = end + 1;
  }
  return true;
}

std::string AccountFor(const std::map<std::string, std::string>& accounts,
                       const std::string& owner) {
  auto it = accounts.find(owner);
  if (it == accounts.end()) it = accounts.find("*");
  return it == accounts.end() ? "" : it->second;
}

SqueueState ParseSqueueState(const std::string& word) {
  std::string w = Trim(word);
  for (char& c : w) c = static_cast<char>(std::toupper(c));
  return w == "RUNNING" || w == "COMPLETING" ? SqueueState::kRunning
                                             : SqueueState::kPending;
}

void ParseSqueue(const std::string& out, const std::string& prefix,
                 SqueueSnapshot* snapshot) {
  snapshot->clear();
  size_t start = 0;
  while (start < out.size()) {
    size_t end = out.find('\n', start);
    if (end == std::string::npos) end = out.size();
    const std::string line = out.substr(start, end - start);
    start = end + 1;
    const size_t bar1 = line.find('|');
    const size_t bar2 = line.find('|', bar1 + 1);
    if (bar1 == std::string::npos || bar2 == std::string::npos) continue;
    const std::string id = Trim(line.substr(0, bar1));
    const std::string state = line.substr(bar1 + 1, bar2 - bar1 - 1);
    const std::string name = Trim(line.substr(bar2 + 1));
    if (name.rfind(prefix, 0) != 0) continue;
    const size_t us = id.find('_');
    if (us == std::string::npos) continue;
    const std::string index = id.substr(us + 1);
    if (index.empty() || !std::isdigit(static_cast<unsigned char>(index[0])))
      continue;  // "123_[4-7]": -r lists pending tasks one by one
    (*snapshot)[name][std::atoi(index.c_str())] = {id.substr(0, us),
                                                   ParseSqueueState(state)};
  }
}

}  // namespace platoonlab::jobs
