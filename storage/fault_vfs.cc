#include "storage/fault_vfs.h"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cstring>
#include <fstream>
#include <mutex>

namespace conelab::storage {
namespace {

enum class Fault { kNone, kFull, kIoError };

std::string g_trigger;
sqlite3_vfs* g_base = nullptr;
sqlite3_vfs g_vfs;
sqlite3_io_methods g_methods;

Fault CurrentFault() {
  struct stat st {};
  if (::stat(g_trigger.c_str(), &st) != 0) return Fault::kNone;
  std::ifstream in(g_trigger);
  std::string word;
  in >> word;
  return word == "ioerr" ? Fault::kIoError : Fault::kFull;
}

// Our file: the base VFS's file object lives right after this header.
struct FaultFile {
  sqlite3_file base;
  sqlite3_file* real() { return reinterpret_cast<sqlite3_file*>(this + 1); }
};

FaultFile* Self(sqlite3_file* f) { return reinterpret_cast<FaultFile*>(f); }
sqlite3_file* Real(sqlite3_file* f) { return Self(f)->real(); }

int Close(sqlite3_file* f) { return Real(f)->pMethods->xClose(Real(f)); }
int Read(sqlite3_file* f, void* buffer, int n, sqlite3_int64 offset) {
  return Real(f)->pMethods->xRead(Real(f), buffer, n, offset);
}
int Write(sqlite3_file* f, const void* buffer, int n, sqlite3_int64 offset) {
  switch (CurrentFault()) {
    case Fault::kIoError:
      return SQLITE_IOERR_WRITE;
    case Fault::kFull: {
      sqlite3_int64 size = 0;
      if (Real(f)->pMethods->xFileSize(Real(f), &size) != SQLITE_OK || offset + n > size) {
        return SQLITE_FULL;
      }
      break;
    }
    case Fault::kNone:
      break;
  }
  return Real(f)->pMethods->xWrite(Real(f), buffer, n, offset);
}
int Truncate(sqlite3_file* f, sqlite3_int64 size) {
  if (CurrentFault() == Fault::kIoError) return SQLITE_IOERR_TRUNCATE;
  return Real(f)->pMethods->xTruncate(Real(f), size);
}
int Sync(sqlite3_file* f, int flags) {
  if (CurrentFault() == Fault::kIoError) return SQLITE_IOERR_FSYNC;
  return Real(f)->pMethods->xSync(Real(f), flags);
}
int FileSize(sqlite3_file* f, sqlite3_int64* size) { return Real(f)->pMethods->xFileSize(Real(f), size); }
int Lock(sqlite3_file* f, int level) { return Real(f)->pMethods->xLock(Real(f), level); }
int Unlock(sqlite3_file* f, int level) { return Real(f)->pMethods->xUnlock(Real(f), level); }
int CheckReservedLock(sqlite3_file* f, int* out) {
  return Real(f)->pMethods->xCheckReservedLock(Real(f), out);
}
int FileControl(sqlite3_file* f, int op, void* arg) {
  return Real(f)->pMethods->xFileControl(Real(f), op, arg);
}
int SectorSize(sqlite3_file* f) { return Real(f)->pMethods->xSectorSize(Real(f)); }
int DeviceCharacteristics(sqlite3_file* f) {
  return Real(f)->pMethods->xDeviceCharacteristics(Real(f));
}
int ShmMap(sqlite3_file* f, int page, int size, int extend, void volatile** out) {
  return Real(f)->pMethods->xShmMap(Real(f), page, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->pMethods->xShmLock(Real(f), offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
int ShmUnmap(sqlite3_file* f, int remove) { return Real(f)->pMethods->xShmUnmap(Real(f), remove); }
int Fetch(sqlite3_file* f, sqlite3_int64 offset, int n, void** out) {
  *out = nullptr;  // no memory-mapped reads: every read goes through xRead
  (void)f, (void)offset, (void)n;
  return SQLITE_OK;
}
int Unfetch(sqlite3_file* f, sqlite3_int64 offset, void* p) {
  (void)f, (void)offset, (void)p;
  return SQLITE_OK;
}

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  FaultFile* self = Self(file);
  std::memset(self, 0, sizeof(FaultFile));
  const int rc = g_base->xOpen(g_base, name, self->real(), flags, out_flags);
  // SQLite calls xClose only when pMethods is set: leave it null if the base open failed.
  self->base.pMethods = self->real()->pMethods != nullptr ? &g_methods : nullptr;
  return rc;
}

}  // namespace

Status RegisterFaultVfs(const std::string& trigger_file) {
  static std::once_flag once;
  int rc = SQLITE_OK;
  std::call_once(once, [&] {
    g_trigger = trigger_file;
    g_base = sqlite3_vfs_find(nullptr);
    if (g_base == nullptr) {
      rc = SQLITE_ERROR;
      return;
    }
    g_vfs = *g_base;
    g_vfs.zName = kFaultVfsName;
    g_vfs.szOsFile = static_cast<int>(sizeof(FaultFile)) + g_base->szOsFile;
    g_vfs.xOpen = Open;
    g_vfs.pNext = nullptr;
    g_methods = sqlite3_io_methods{3,        Close,     Read,        Write,         Truncate,
                                   Sync,     FileSize,  Lock,        Unlock,        CheckReservedLock,
                                   FileControl, SectorSize, DeviceCharacteristics, ShmMap, ShmLock,
                                   ShmBarrier, ShmUnmap, Fetch,     Unfetch};
    rc = sqlite3_vfs_register(&g_vfs, 0);
  });
  if (rc != SQLITE_OK) return Internal("cannot register the fault-injecting SQLite VFS");
  return Status::Ok();
}

}  // namespace conelab::storage
