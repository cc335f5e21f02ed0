#include "store/fault_vfs.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>

namespace platoonlab::store {
namespace {

sqlite3_vfs* g_base = nullptr;
std::string g_control;  // the control file's path
sqlite3_vfs g_vfs;
sqlite3_io_methods g_methods;

// Each open file: the default VFS's file right behind our header.
struct FaultFile {
  sqlite3_file header;
  sqlite3_file* real() { return reinterpret_cast<sqlite3_file*>(this + 1); }
};

// The code `method` must fail with now, or SQLITE_OK.
int Injected(const char* method) {
  struct stat st {};
  if (stat(g_control.c_str(), &st) != 0) return SQLITE_OK;
  std::FILE* f = std::fopen(g_control.c_str(), "r");
  if (!f) return SQLITE_OK;
  char name[32] = {0}, code[32] = {0};
  const int n = std::fscanf(f, "%31s %31s", name, code);
  std::fclose(f);
  if (n != 2 || std::strcmp(name, method) != 0) return SQLITE_OK;
  if (std::strcmp(code, "BUSY") == 0) return SQLITE_BUSY;
  if (std::strcmp(code, "FULL") == 0) return SQLITE_FULL;
  if (std::strcmp(code, "IOERR") == 0) {
    return std::strcmp(method, "xWrite") == 0  ? SQLITE_IOERR_WRITE
           : std::strcmp(method, "xSync") == 0 ? SQLITE_IOERR_FSYNC
                                               : SQLITE_IOERR_LOCK;
  }
  return SQLITE_OK;
}

sqlite3_file* Real(sqlite3_file* f) {
  return reinterpret_cast<FaultFile*>(f)->real();
}

int Close(sqlite3_file* f) { return Real(f)->pMethods->xClose(Real(f)); }
int Read(sqlite3_file* f, void* buf, int n, sqlite3_int64 off) {
  return Real(f)->pMethods->xRead(Real(f), buf, n, off);
}
int Write(sqlite3_file* f, const void* buf, int n, sqlite3_int64 off) {
  const int rc = Injected("xWrite");
  return rc != SQLITE_OK ? rc : Real(f)->pMethods->xWrite(Real(f), buf, n, off);
}
int Truncate(sqlite3_file* f, sqlite3_int64 size) {
  return Real(f)->pMethods->xTruncate(Real(f), size);
}
int Sync(sqlite3_file* f, int flags) {
  const int rc = Injected("xSync");
  return rc != SQLITE_OK ? rc : Real(f)->pMethods->xSync(Real(f), flags);
}
int FileSize(sqlite3_file* f, sqlite3_int64* size) {
  return Real(f)->pMethods->xFileSize(Real(f), size);
}
int Lock(sqlite3_file* f, int level) {
  const int rc = Injected("xLock");
  return rc != SQLITE_OK ? rc : Real(f)->pMethods->xLock(Real(f), level);
}
int Unlock(sqlite3_file* f, int level) {
  return Real(f)->pMethods->xUnlock(Real(f), level);
}
int CheckReservedLock(sqlite3_file* f, int* out) {
  return Real(f)->pMethods->xCheckReservedLock(Real(f), out);
}
int FileControl(sqlite3_file* f, int op, void* arg) {
  return Real(f)->pMethods->xFileControl(Real(f), op, arg);
}
int SectorSize(sqlite3_file* f) {
  return Real(f)->pMethods->xSectorSize(Real(f));
}
int DeviceCharacteristics(sqlite3_file* f) {
  return Real(f)->pMethods->xDeviceCharacteristics(Real(f));
}
int ShmMap(sqlite3_file* f, int region, int size, int extend,
           void volatile** out) {
  return Real(f)->pMethods->xShmMap(Real(f), region, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->pMethods->xShmLock(Real(f), offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
int ShmUnmap(sqlite3_file* f, int del) {
  return Real(f)->pMethods->xShmUnmap(Real(f), del);
}
int Fetch(sqlite3_file* f, sqlite3_int64 off, int n, void** out) {
  return Real(f)->pMethods->xFetch(Real(f), off, n, out);
}
int Unfetch(sqlite3_file* f, sqlite3_int64 off, void* p) {
  return Real(f)->pMethods->xUnfetch(Real(f), off, p);
}

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags,
         int* out_flags) {
  auto* ff = reinterpret_cast<FaultFile*>(file);
  ff->header.pMethods = nullptr;
  const int rc = g_base->xOpen(g_base, name, ff->real(), flags, out_flags);
  if (rc == SQLITE_OK && ff->real()->pMethods) ff->header.pMethods = &g_methods;
  return rc;
}

}  // namespace

void InstallFaultVfsIfAsked() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* control = std::getenv("PLATOONLAB_FAULT_FILE");
    if (!control || !*control) return;
    g_base = sqlite3_vfs_find(nullptr);
    if (!g_base) return;
    g_control = control;
    g_vfs = *g_base;
    g_vfs.zName = "platoonlab-faults";
    g_vfs.szOsFile = static_cast<int>(sizeof(FaultFile)) + g_base->szOsFile;
    g_vfs.xOpen = Open;
    g_methods = sqlite3_io_methods{3,
                                   Close,
                                   Read,
                                   Write,
                                   Truncate,
                                   Sync,
                                   FileSize,
                                   Lock,
                                   Unlock,
                                   CheckReservedLock,
                                   FileControl,
                                   SectorSize,
                                   DeviceCharacteristics,
                                   ShmMap,
                                   ShmLock,
                                   ShmBarrier,
                                   ShmUnmap,
                                   Fetch,
                                   Unfetch};
    sqlite3_vfs_register(&g_vfs, /*makeDflt=*/1);
  });
}

}  // namespace platoonlab::store
