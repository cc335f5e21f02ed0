#include "jobs/spool_fs.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace platoonlab::jobs::spool {
namespace {

std::string Errno(int e) {
  if (e == ELOOP) return "is a symlink (not followed inside the spool)";
  return std::strerror(e);
}

}  // namespace

Fd& Fd::operator=(Fd&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) close(fd_);
    fd_ = o.release();
  }
  return *this;
}

Fd::~Fd() {
  if (fd_ >= 0) close(fd_);
}

Status OpenRoot(const std::string& root, Fd* out) {
  const int fd = open(root.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return Status::IoError(root, std::strerror(errno));
  *out = Fd(fd);
  return Status::Ok();
}

Status OpenDirUnder(int dir, std::string_view rel, bool create, Fd* out) {
  if (rel.empty() || rel.front() == '/')
    return Status::InvalidArgument(std::string(rel),
                                   "must be a path inside the spool");
  Fd cur(fcntl(dir, F_DUPFD_CLOEXEC, 0));
  if (cur.get() < 0) return Status::IoError("spool", std::strerror(errno));
  size_t start = 0;
  while (start < rel.size()) {
    size_t end = rel.find('/', start);
    if (end == std::string_view::npos) end = rel.size();
    const std::string part(rel.substr(start, end - start));
    start = end + 1;
    if (part.empty() && start >= rel.size()) break;  // a trailing '/'
    if (part.empty() || part == "." || part == "..") {
      return Status::InvalidArgument(std::string(rel),
                                     "must be a path inside the spool (no "
                                     "'..', '.' or empty components)");
    }
    int fd = openat(cur.get(), part.c_str(),
                    O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    if (fd < 0 && errno == ENOENT && create) {
      if (mkdirat(cur.get(), part.c_str(), 0755) != 0 && errno != EEXIST)
        return Status::IoError(std::string(rel), std::strerror(errno));
      fd = openat(cur.get(), part.c_str(),
                  O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC);
    }
    if (fd < 0) {
      const int e = errno;
      // O_NOFOLLOW | O_DIRECTORY on a symlink: ELOOP or ENOTDIR.
      struct stat st {};
      const bool link =
          fstatat(cur.get(), part.c_str(), &st, AT_SYMLINK_NOFOLLOW) == 0 &&
          S_ISLNK(st.st_mode);
      if (e == ENOENT)
        return Status::NotFound(std::string(rel), "no such folder");
      return Status::IoError(
          std::string(rel),
          "'" + part + "' " + (link ? Errno(ELOOP) : Errno(e)));
    }
    cur = Fd(fd);
  }
  *out = std::move(cur);
  return Status::Ok();
}

Status ReadFileAt(int dir, const std::string& name, size_t max_bytes,
                  std::string* out) {
  const int fd =
      openat(dir, name.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int e = errno;
    return e == ENOENT ? Status::NotFound(name, "no such file")
                       : Status::IoError(name, Errno(e));
  }
  Fd file(fd);
  struct stat st {};
  if (fstat(fd, &st) != 0) return Status::IoError(name, std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    return Status::IoError(name, "is not a regular file");
  if (static_cast<uint64_t>(st.st_size) > max_bytes) {
    return Status::ResourceExhausted(
        name, "larger than " + std::to_string(max_bytes) + " bytes");
  }
  // No more than fstat said, nor than the bound: a file still growing is
  // cut, and its checksum then fails.
  std::string data(static_cast<size_t>(st.st_size), '\0');
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = read(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return Status::IoError(name, std::strerror(errno));
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  data.resize(done);
  *out = std::move(data);
  return Status::Ok();
}

Status WriteFileAtomicAt(int dir, const std::string& name,
                         std::string_view data) {
  const std::string tmp = name + ".tmp." + std::to_string(getpid());
  int fd = -1;
  for (int tries = 0; fd < 0 && tries < 2; ++tries) {
    fd = openat(dir, tmp.c_str(),
                O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    // Left by an earlier run of this pid, or planted: never opened, removed.
    if (fd < 0 && errno == EEXIST) (void)unlinkat(dir, tmp.c_str(), 0);
  }
  if (fd < 0) return Status::IoError(name, Errno(errno));
  size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = write(fd, data.data() + done, data.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      close(fd);
      unlinkat(dir, tmp.c_str(), 0);
      return Status::IoError(name, std::strerror(e));
    }
    done += static_cast<size_t>(n);
  }
  // Synced before the rename: a reader on another node never sees the name
  // of a file whose bytes are not there.
  if (fsync(fd) != 0 || close(fd) != 0) {
    const int e = errno;
    unlinkat(dir, tmp.c_str(), 0);
    return Status::IoError(name, std::strerror(e));
  }
  if (renameat(dir, tmp.c_str(), dir, name.c_str()) != 0) {
    const int e = errno;
    unlinkat(dir, tmp.c_str(), 0);
    return Status::IoError(name, std::strerror(e));
  }
  return Status::Ok();
}

}  // namespace platoonlab::jobs::spool
