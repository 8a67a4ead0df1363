// A fault-injecting SQLite VFS for tests of storage failures: it forwards every call to the
// default VFS, except while its trigger file exists. The trigger file's first word selects the
// fault:
//   full   writes that would grow a file fail with SQLITE_FULL (a disk with no space left;
//          overwriting pages already allocated still works, as on a real full disk)
//   ioerr  every write and sync fails with SQLITE_IOERR (a failing device)
// Removing the file ends the fault. The server enables it with --storage-fault-file (a test hook).
#pragma once

#include <string>

#include "core/common/status.h"

namespace conelab::storage {

inline constexpr const char* kFaultVfsName = "conelab-faults";

// Registers the VFS (idempotent; the trigger path of the first call is kept).
Status RegisterFaultVfs(const std::string& trigger_file);

}  // namespace conelab::storage
