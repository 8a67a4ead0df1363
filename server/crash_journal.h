// The crash journal: which campaign was running when conelab-rigd died of a fatal error — a fatal
// signal (SIGSEGV, SIGBUS, SIGFPE, SIGILL) or an abort (a broken invariant, an exception nobody
// caught, std::bad_alloc among them). The next start reads it to tell a campaign that crashes the
// server from one a kill, a power cut or an operator interrupted: the first resumes once, and
// after a second crash it is quarantined (FAILED with the reason) instead of crash-looping the rig.
// A SIGKILL (kill -9, the kernel's OOM killer) leaves no entry: it cannot be told from a power cut.
//
// One journal per process. The signal handler only write()s to a file opened in advance and then
// re-raises the signal with its default action (the core dump and exit status stay as they were).
#pragma once

#include <string>
#include <vector>

#include "core/common/status.h"

namespace conelab::server {

struct CrashRecord {
  std::string campaign_id;
  std::string cause;  // the signal's name, e.g. "SIGABRT"
};

// Reads the journal at `path` (absent: no crash).
std::vector<CrashRecord> ReadCrashJournal(const std::string& path);
// Empties it, once what it held has been recorded.
Status ClearCrashJournal(const std::string& path);

// Opens the journal at `path` for appending and installs the fatal-signal handlers.
Status InstallCrashJournal(const std::string& path);

// The campaign now running ("" when none): what a crash from now on is blamed on.
// Async-signal-safe to read; call from one thread (the executor).
void SetCrashJournalCampaign(const std::string& campaign_id);

}  // namespace conelab::server
