// Spool files that nothing planted can stall or redirect. A spool is shared
// with every compute node: a FIFO, a device, a symlink or a huge file may sit
// where a task, result or marker file is expected. Every read here opens with
// O_NOFOLLOW | O_NONBLOCK (a FIFO does not block the opener), checks with
// fstat that it is a regular file within a size bound, and reads no more;
// every write goes to a fresh O_EXCL | O_NOFOLLOW file beside its target,
// then is renamed into place. Folders are opened one component at a time
// from the spool root with O_NOFOLLOW, so that no path leaves the spool.
#ifndef PLATOONLAB_JOBS_SPOOL_FS_H_
#define PLATOONLAB_JOBS_SPOOL_FS_H_

#include <string>
#include <string_view>

#include "simcore/status.h"

namespace platoonlab::jobs::spool {

using simcore::Status;

// An open file descriptor, closed with its owner.
class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(Fd&& o) noexcept : fd_(o.release()) {}
  Fd& operator=(Fd&& o) noexcept;
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd();
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_ = -1;
};

// The spool root itself (a folder; it may be reached through a symlink,
// which its operator chose).
Status OpenRoot(const std::string& root, Fd* out);
// The folder `rel` under `dir`: each component opened with O_NOFOLLOW |
// O_DIRECTORY, made (mode 0755) when missing and `create`. Empty, "." and
// ".." components and absolute paths are refused (InvalidArgument naming
// `rel`); a symlink is refused (IoError).
Status OpenDirUnder(int dir, std::string_view rel, bool create, Fd* out);

// Reads the regular file `name` (relative to `dir`, or AT_FDCWD and a path):
// NotFound when missing, IoError for a symlink, FIFO, device or folder,
// ResourceExhausted beyond `max_bytes`.
Status ReadFileAt(int dir, const std::string& name, size_t max_bytes,
                  std::string* out);
// Writes `name` aside (a fresh name.tmp.<pid>), syncs it, renames it into
// place (a symlink at `name` is replaced, never followed).
Status WriteFileAtomicAt(int dir, const std::string& name,
                         std::string_view data);

}  // namespace platoonlab::jobs::spool

#endif  // PLATOONLAB_JOBS_SPOOL_FS_H_
