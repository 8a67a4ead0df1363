// Test support: a scripted device on the master side of a pseudo-terminal (a driver opens its
// slave as a serial port), and reading an Inclinometer until it fails or the time is up.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "rig/interfaces.h"

namespace conelab::rig::testing {

inline double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

class PtyDevice {
 public:
  // `step(received)`: called every ~10 ms with the bytes the host sent since (maybe none); what
  // it returns is sent to the host.
  explicit PtyDevice(std::function<std::string(const std::string& received)> step) : step_(std::move(step)) {
    master_ = posix_openpt(O_RDWR | O_NOCTTY);
    grantpt(master_);
    unlockpt(master_);
    path_ = ptsname(master_);
    thread_ = std::thread([this] { Run(); });
  }
  ~PtyDevice() {
    stop_ = true;
    thread_.join();
    close(master_);
  }
  const std::string& path() const { return path_; }

 private:
  void Run() {
    while (!stop_) {
      std::string received;
      pollfd p{master_, POLLIN, 0};
      if (poll(&p, 1, 10) == 1) {
        char buf[256];
        const ssize_t n = read(master_, buf, sizeof buf);
        if (n > 0) received.assign(buf, static_cast<size_t>(n));
      }
      const std::string out = step_(received);
      if (!out.empty()) (void)!write(master_, out.data(), out.size());
    }
  }
  std::function<std::string(const std::string&)> step_;
  int master_ = -1;
  std::string path_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

// Reads `inclinometer` every millisecond for `seconds` or until a read fails: that status.
inline Status ReadFor(Inclinometer& inclinometer, double seconds, std::vector<TiltReading>* readings) {
  const double start = Now();
  while (Now() - start < seconds) {
    CONELAB_RETURN_IF_ERROR(inclinometer.Read(readings));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return Status::Ok();
}

}  // namespace conelab::rig::testing
