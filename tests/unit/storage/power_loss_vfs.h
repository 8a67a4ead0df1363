// A power-loss SQLite VFS for tests, after SQLite's own crash tests: it forwards every call to the
// default VFS and keeps, per file, an undo log of the writes and truncations made since the file
// was last synced. PowerLoss() then puts every file back the way a power cut would leave it:
//   kDropUnsynced  every unsynced write is lost (a write-back cache that never reached the disk)
//   kTornPrefix    the unsynced writes reached the disk in order up to a point chosen by the seed,
//                  and the write at that point is torn at a 512-byte sector boundary
// The crash itself is armed to strike inside the N-th write from now (ArmCrash): that write and
// everything after it never reach the disk (they report success to SQLite, as a dying machine's
// cache would), so the store can be closed afterwards without its closing writes counting.
//
// Single process; the writer and reader connections may be on different threads (one mutex).
#pragma once

#include <cstdint>
#include <string>

#include "core/common/status.h"

namespace conelab::storage::testing {

inline constexpr const char* kPowerLossVfsName = "conelab-power-loss";

enum class PowerLossMode { kDropUnsynced, kTornPrefix };

// Registers the VFS (idempotent).
Status RegisterPowerLossVfs();
// Forgets every undo log and disarms (a fresh database).
void ResetPowerLoss();
// The machine dies inside the `writes`-th write from now (1 = the next one).
void ArmCrash(int64_t writes);
// Writes left before the armed crash (-1: disarmed): a workload's write count.
int64_t WritesLeft();
// True once the armed crash has struck.
bool Crashed();
// Applies the power cut to every file written through the VFS (call after the store is closed),
// removes the shared-memory index (never synced, rebuilt by SQLite), and disarms.
void PowerLoss(PowerLossMode mode, uint64_t seed);

}  // namespace conelab::storage::testing
