// Who is on the other end: the socket's peer, the real client behind a trusted
// reverse proxy, and how many connections (or, through the proxy, requests)
// each address holds at once.
#ifndef PLATOONLAB_HTTP_PEERS_H_
#define PLATOONLAB_HTTP_PEERS_H_

#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

namespace platoonlab::http {

// The numeric address in its canonical text ("127.0.0.1", "::1"; an
// IPv4-mapped IPv6 address as IPv4); empty when `text` is not an IP address.
std::string CanonicalAddress(std::string_view text);

// The socket's peer address, canonical; empty when unknown.
std::string PeerAddress(int fd);

// The client a proxy names in X-Forwarded-For: the last element (the one the
// proxy itself appended; the ones before it are whatever the client sent),
// canonical; empty when it is not an IP address.
std::string LastForwardedFor(std::string_view header);

// Counts holders per address, up to `limit` each.
class PeerCounter {
 public:
  explicit PeerCounter(int limit) : limit_(limit) {}
  PeerCounter(const PeerCounter&) = delete;
  PeerCounter& operator=(const PeerCounter&) = delete;

  // Takes one of the address's places; false (nothing taken) at the limit.
  bool Acquire(const std::string& address);
  void Release(const std::string& address);
  int limit() const { return limit_; }
  int Count(const std::string& address) const;

 private:
  const int limit_;
  mutable std::mutex mu_;
  std::map<std::string, int> held_;  // guarded by mu_; no zero entries
};

}  // namespace platoonlab::http

#endif  // PLATOONLAB_HTTP_PEERS_H_
