#include "server/crash_journal.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <fstream>
#include <sstream>

namespace conelab::server {
namespace {

constexpr int kFatalSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

int g_journal_fd = -1;
// The running campaign's id: written by the executor, read by the handler. The length is
// published last, so the handler never reads a half-written id.
char g_campaign[80];
std::atomic<size_t> g_campaign_length{0};

const char* SignalName(int signal_number) {
  switch (signal_number) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGFPE: return "SIGFPE";
    case SIGILL: return "SIGILL";
    case SIGABRT: return "SIGABRT";
    default: return "SIGNAL";
  }
}

void OnFatalSignal(int signal_number) {
  const size_t length = g_campaign_length.load();
  if (g_journal_fd >= 0 && length > 0) {
    char line[128];
    size_t n = 0;
    std::memcpy(line, g_campaign, length);
    n += length;
    line[n++] = ' ';
    const char* name = SignalName(signal_number);
    const size_t name_length = std::strlen(name);
    std::memcpy(line + n, name, name_length);
    n += name_length;
    line[n++] = '\n';
    ssize_t written = write(g_journal_fd, line, n);
    (void)written;
    fsync(g_journal_fd);
  }
  signal(signal_number, SIG_DFL);
  raise(signal_number);
}

}  // namespace

std::vector<CrashRecord> ReadCrashJournal(const std::string& path) {
  std::vector<CrashRecord> records;
  std::ifstream in(path);
  std::string line;
  while (in && std::getline(in, line)) {
    std::istringstream fields(line);
    CrashRecord r;
    if (fields >> r.campaign_id >> r.cause) records.push_back(r);
  }
  return records;
}

Status ClearCrashJournal(const std::string& path) {
  if (std::ofstream(path, std::ios::trunc).fail()) {
    return Internal("cannot empty the crash journal " + path);
  }
  return Status::Ok();
}

Status InstallCrashJournal(const std::string& path) {
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0600);
  if (fd < 0) return Internal("cannot open the crash journal " + path + ": " + std::strerror(errno));
  g_journal_fd = fd;
  for (const int s : kFatalSignals) {
    struct sigaction action {};
    action.sa_handler = OnFatalSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;  // the handler restores the default action itself
    sigaction(s, &action, nullptr);
  }
  return Status::Ok();
}

void SetCrashJournalCampaign(const std::string& campaign_id) {
  g_campaign_length.store(0);
  const size_t length = std::min(campaign_id.size(), sizeof g_campaign);
  std::memcpy(g_campaign, campaign_id.data(), length);
  g_campaign_length.store(length);
}

}  // namespace conelab::server
