// The TCP face of an emulated GCS controller: listens on a loopback address, reads each
// client's bytes as GCS does (a single-byte command — #5, #7, #24 — stands alone; everything else
// is a line ending in LF), hands them to the HexapodEmulator and writes its answers back, and
// ticks the emulator in real time at its servo rate. A disconnect fault closes every client
// and refuses new ones.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/common/status.h"
#include "rig/hardware/emu/hexapod_emulator.h"

namespace conelab::rig {

class GcsServer {
 public:
  // `listen`: HOST:PORT on loopback (127.0.0.0/8; port 0 picks one). Starts serving.
  static StatusOr<std::unique_ptr<GcsServer>> Start(const std::string& listen, HexapodEmulatorOptions options);
  ~GcsServer();
  int port() const { return port_; }
  HexapodEmulator& emulator() { return *emulator_; }

 private:
  GcsServer() = default;
  void AcceptLoop();
  void Serve(int fd);
  void TickLoop(double servo_rate_hz);
  std::unique_ptr<HexapodEmulator> emulator_;
  int listen_fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stopping_{false};
  std::mutex clients_mutex_;
  std::vector<int> clients_;
  std::vector<std::thread> threads_;
  std::thread accept_thread_, tick_thread_;
};

}  // namespace conelab::rig
