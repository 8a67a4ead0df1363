#include "power_loss_vfs.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <vector>

namespace conelab::storage::testing {
namespace {

constexpr int64_t kSector = 512;

// What a write or truncation replaced: enough to put the file back.
struct Undo {
  bool truncate = false;
  int64_t offset = 0;        // write: where; truncate: the new size
  std::string old_bytes;     // the bytes it overwrote (write) or cut off (truncate)
  std::string new_bytes;     // write: what it wrote (a torn write keeps part of it)
  int64_t old_size = 0;      // the file's size before
};

std::mutex g_mutex;
std::map<std::string, std::vector<Undo>> g_unsynced;  // by path, in order
int64_t g_countdown = -1;                              // writes until the crash; -1 = disarmed
bool g_crashed = false;
sqlite3_vfs* g_base = nullptr;
sqlite3_vfs g_vfs;
sqlite3_io_methods g_methods;

struct LossFile {
  sqlite3_file base;
  const std::string* path;  // interned in g_paths; null for anonymous temporary files
  sqlite3_file* real() { return reinterpret_cast<sqlite3_file*>(this + 1); }
};
std::map<std::string, std::unique_ptr<std::string>> g_paths;

LossFile* Self(sqlite3_file* f) { return reinterpret_cast<LossFile*>(f); }
sqlite3_file* Real(sqlite3_file* f) { return Self(f)->real(); }

int64_t SizeOf(sqlite3_file* f) {
  sqlite3_int64 size = 0;
  Real(f)->pMethods->xFileSize(Real(f), &size);
  return size;
}

std::string ReadRange(sqlite3_file* f, int64_t offset, int64_t n) {
  std::string out(static_cast<size_t>(std::max<int64_t>(0, n)), '\0');
  if (n > 0) Real(f)->pMethods->xRead(Real(f), out.data(), static_cast<int>(n), offset);
  return out;
}

int Close(sqlite3_file* f) { return Real(f)->pMethods->xClose(Real(f)); }
int Read(sqlite3_file* f, void* buffer, int n, sqlite3_int64 offset) {
  return Real(f)->pMethods->xRead(Real(f), buffer, n, offset);
}
int Write(sqlite3_file* f, const void* buffer, int n, sqlite3_int64 offset) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_crashed) return SQLITE_OK;  // the machine is dead: nothing reaches the disk
  if (g_countdown > 0 && --g_countdown == 0) {
    g_crashed = true;  // power fails inside this write: none of it lands
    return SQLITE_OK;
  }
  if (Self(f)->path != nullptr) {
    Undo u;
    u.offset = offset;
    u.old_size = SizeOf(f);
    u.old_bytes = ReadRange(f, offset, std::min<int64_t>(n, u.old_size - offset));
    u.new_bytes.assign(static_cast<const char*>(buffer), static_cast<size_t>(n));
    g_unsynced[*Self(f)->path].push_back(std::move(u));
  }
  return Real(f)->pMethods->xWrite(Real(f), buffer, n, offset);
}
int Truncate(sqlite3_file* f, sqlite3_int64 size) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_crashed) return SQLITE_OK;
  if (Self(f)->path != nullptr) {
    Undo u;
    u.truncate = true;
    u.offset = size;
    u.old_size = SizeOf(f);
    u.old_bytes = ReadRange(f, size, u.old_size - size);
    g_unsynced[*Self(f)->path].push_back(std::move(u));
  }
  return Real(f)->pMethods->xTruncate(Real(f), size);
}
int Sync(sqlite3_file* f, int flags) {
  std::lock_guard<std::mutex> lock(g_mutex);
  if (g_crashed) return SQLITE_OK;
  const int rc = Real(f)->pMethods->xSync(Real(f), flags);
  if (rc == SQLITE_OK && Self(f)->path != nullptr) g_unsynced.erase(*Self(f)->path);
  return rc;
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
int DeviceCharacteristics(sqlite3_file*) { return 0; }  // promise nothing: no atomic writes
int ShmMap(sqlite3_file* f, int page, int size, int extend, void volatile** out) {
  return Real(f)->pMethods->xShmMap(Real(f), page, size, extend, out);
}
int ShmLock(sqlite3_file* f, int offset, int n, int flags) {
  return Real(f)->pMethods->xShmLock(Real(f), offset, n, flags);
}
void ShmBarrier(sqlite3_file* f) { Real(f)->pMethods->xShmBarrier(Real(f)); }
int ShmUnmap(sqlite3_file* f, int remove) {
  bool crashed;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    crashed = g_crashed;
  }
  return Real(f)->pMethods->xShmUnmap(Real(f), crashed ? 0 : remove);
}
int Fetch(sqlite3_file*, sqlite3_int64, int, void** out) {
  *out = nullptr;  // no memory-mapped reads: every access goes through xRead/xWrite
  return SQLITE_OK;
}
int Unfetch(sqlite3_file*, sqlite3_int64, void*) { return SQLITE_OK; }

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  LossFile* self = Self(file);
  std::memset(static_cast<void*>(self), 0, sizeof(LossFile));
  if (name != nullptr) {
    std::lock_guard<std::mutex> lock(g_mutex);
    std::unique_ptr<std::string>& interned = g_paths[name];
    if (!interned) interned = std::make_unique<std::string>(name);
    self->path = interned.get();
  }
  const int rc = g_base->xOpen(g_base, name, self->real(), flags, out_flags);
  self->base.pMethods = self->real()->pMethods != nullptr ? &g_methods : nullptr;
  return rc;
}

int Delete(sqlite3_vfs*, const char* name, int sync_dir) {
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (g_crashed) return SQLITE_OK;
    g_unsynced.erase(name);
  }
  return g_base->xDelete(g_base, name, sync_dir);
}

// Puts bytes back with POSIX calls (every connection is closed by now).
void Restore(int fd, const Undo& u, int64_t keep_new_bytes) {
  if (u.truncate) {
    if (pwrite(fd, u.old_bytes.data(), u.old_bytes.size(), u.offset) < 0) return;
    return;
  }
  // The first keep_new_bytes of the write stay; the rest of the range gets its old bytes back.
  const int64_t old_covered = static_cast<int64_t>(u.old_bytes.size());
  if (keep_new_bytes < old_covered) {
    if (pwrite(fd, u.old_bytes.data() + keep_new_bytes,
               static_cast<size_t>(old_covered - keep_new_bytes), u.offset + keep_new_bytes) < 0) {
      return;
    }
  }
  const int64_t size = keep_new_bytes > 0 ? std::max(u.old_size, u.offset + keep_new_bytes) : u.old_size;
  if (size < u.offset + static_cast<int64_t>(u.new_bytes.size())) (void)ftruncate(fd, size);
}

}  // namespace

Status RegisterPowerLossVfs() {
  static std::once_flag once;
  int rc = SQLITE_OK;
  std::call_once(once, [&] {
    g_base = sqlite3_vfs_find(nullptr);
    if (g_base == nullptr) {
      rc = SQLITE_ERROR;
      return;
    }
    g_vfs = *g_base;
    g_vfs.zName = kPowerLossVfsName;
    g_vfs.szOsFile = static_cast<int>(sizeof(LossFile)) + g_base->szOsFile;
    g_vfs.xOpen = Open;
    g_vfs.xDelete = Delete;
    g_vfs.pNext = nullptr;
    g_methods = sqlite3_io_methods{3,        Close,     Read,        Write,         Truncate,
                                   Sync,     FileSize,  Lock,        Unlock,        CheckReservedLock,
                                   FileControl, SectorSize, DeviceCharacteristics, ShmMap, ShmLock,
                                   ShmBarrier, ShmUnmap, Fetch,     Unfetch};
    rc = sqlite3_vfs_register(&g_vfs, 0);
  });
  if (rc != SQLITE_OK) return Internal("cannot register the power-loss SQLite VFS");
  return Status::Ok();
}

void ResetPowerLoss() {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_unsynced.clear();
  g_countdown = -1;
  g_crashed = false;
}

void ArmCrash(int64_t writes) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_countdown = writes;
}

int64_t WritesLeft() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_countdown;
}

bool Crashed() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return g_crashed;
}

void PowerLoss(PowerLossMode mode, uint64_t seed) {
  std::lock_guard<std::mutex> lock(g_mutex);
  std::mt19937_64 rng(seed);
  for (auto& [path, log] : g_unsynced) {
    const int fd = ::open(path.c_str(), O_RDWR);
    if (fd < 0) continue;
    const size_t n = log.size();
    // Drop: none of the unsynced writes stay. Torn prefix: the first `kept` stay, the next one
    // is torn at a sector boundary, the rest are lost.
    size_t kept = 0;
    if (mode == PowerLossMode::kTornPrefix) kept = static_cast<size_t>(rng() % (n + 1));
    for (size_t i = n; i-- > kept;) {
      int64_t keep_bytes = 0;
      if (i == kept && mode == PowerLossMode::kTornPrefix && !log[i].truncate) {
        const int64_t sectors = static_cast<int64_t>(log[i].new_bytes.size()) / kSector;
        keep_bytes = sectors > 0 ? kSector * static_cast<int64_t>(rng() % static_cast<uint64_t>(sectors + 1)) : 0;
      }
      Restore(fd, log[i], keep_bytes);
    }
    ::close(fd);
  }
  // The shared-memory wal-index is never synced: after a power cut it is whatever it is; SQLite
  // rebuilds it from the WAL. Model the worst: gone.
  for (const auto& [path, interned] : g_paths) {
    if (path.size() > 4 && path.compare(path.size() - 4, 4, "-wal") == 0) {
      ::unlink((path.substr(0, path.size() - 4) + "-shm").c_str());
    }
  }
  g_unsynced.clear();
  g_countdown = -1;
  g_crashed = false;
}

}  // namespace conelab::storage::testing
