#include "http/peers.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstring>

namespace platoonlab::http {
namespace {

std::string Text(int family, const void* addr) {
  char buf[INET6_ADDRSTRLEN] = {};
  if (!inet_ntop(family, addr, buf, sizeof buf)) return {};
  return buf;
}

std::string FromIn6(const in6_addr& a) {
  if (IN6_IS_ADDR_V4MAPPED(&a)) {
    in_addr v4;
    std::memcpy(&v4, a.s6_addr + 12, 4);
    return Text(AF_INET, &v4);
  }
  return Text(AF_INET6, &a);
}

}  // namespace

std::string CanonicalAddress(std::string_view text) {
  if (text.empty() || text.size() > INET6_ADDRSTRLEN) return {};
  const std::string s(text);
  in_addr v4;
  if (inet_pton(AF_INET, s.c_str(), &v4) == 1) return Text(AF_INET, &v4);
  in6_addr v6;
  if (inet_pton(AF_INET6, s.c_str(), &v6) == 1) return FromIn6(v6);
  return {};
}

std::string PeerAddress(int fd) {
  sockaddr_storage ss{};
  socklen_t len = sizeof ss;
  if (getpeername(fd, reinterpret_cast<sockaddr*>(&ss), &len) != 0) return {};
  if (ss.ss_family == AF_INET)
    return Text(AF_INET, &reinterpret_cast<sockaddr_in*>(&ss)->sin_addr);
  if (ss.ss_family == AF_INET6)
    return FromIn6(reinterpret_cast<sockaddr_in6*>(&ss)->sin6_addr);
  return {};
}

std::string LastForwardedFor(std::string_view header) {
  const size_t comma = header.rfind(',');
  std::string_view last =
      comma == std::string_view::npos ? header : header.substr(comma + 1);
  while (!last.empty() && (last.front() == ' ' || last.front() == '\t'))
    last.remove_prefix(1);
  while (!last.empty() && (last.back() == ' ' || last.back() == '\t'))
    last.remove_suffix(1);
  return CanonicalAddress(last);
}

bool PeerCounter::Acquire(const std::string& address) {
  std::lock_guard<std::mutex> lock(mu_);
  int& n = held_[address];
  if (n >= limit_) {
    if (n == 0) held_.erase(address);
    return false;
  }
  ++n;
  return true;
}

void PeerCounter::Release(const std::string& address) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = held_.find(address);
  if (it != held_.end() && --it->second <= 0) held_.erase(it);
}

int PeerCounter::Count(const std::string& address) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = held_.find(address);
  return it == held_.end() ? 0 : it->second;
}

}  // namespace platoonlab::http
