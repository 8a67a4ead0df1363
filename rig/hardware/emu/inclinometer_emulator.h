// An emulated BW-VG-class inclinometer on a pseudo-terminal: it opens the pty (a driver opens
// its slave as a serial port), runs the twin's device model (core/sensor: the MEMS sensors and
// the fusion filter of a device profile) on a motion — at rest, or a classical cone about the
// sensor — at 1 kHz of real time, and sends its readings in the device's own 0x84 frames at the
// automatic output rate the host set (0x0C, acknowledged with 0x8C); it answers 0x04 with the
// latest angles. For the drivers' tests and for rigd's hardware backend without hardware
// (conelab-emu-inclinometer).
//
// Faults, at T seconds: corrupt (from T every tenth frame has a flipped bit), noise (from T
// random bytes between frames), drop (from T every other frame is not sent), stall (from T
// nothing is sent), disconnect (at T the pty is closed).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "core/common/status.h"
#include "core/motion/motion.h"
#include "rig/hardware/bwvg.h"

namespace conelab::rig {

enum class InclinometerFaultKind { kCorrupt, kNoise, kDrop, kStall, kDisconnect };
struct InclinometerFault {
  InclinometerFaultKind kind = InclinometerFaultKind::kCorrupt;
  double at_s = 0.0;
};
StatusOr<InclinometerFault> ParseInclinometerFault(std::string_view text);

struct InclinometerEmulatorOptions {
  std::string device = "bw-vg500";       // the device profile the readings come from
  std::optional<MotionSpec> motion;      // none: at rest, level
  bwvg::FrameFormat format;
  double initial_rate_hz = 0.0;          // automatic output before the host sets one (0: none)
  uint64_t seed = 1;
  std::vector<InclinometerFault> faults;
};

class InclinometerEmulator {
 public:
  static StatusOr<std::unique_ptr<InclinometerEmulator>> Start(InclinometerEmulatorOptions options);
  ~InclinometerEmulator();
  // The pty's slave: what a driver opens ("/dev/pts/N").
  const std::string& path() const { return path_; }
  int64_t frames_sent() const { return frames_sent_.load(); }

 private:
  InclinometerEmulator() = default;
  void Run();
  InclinometerEmulatorOptions options_;
  int master_ = -1;
  std::string path_;
  std::atomic<bool> stopping_{false};
  std::atomic<int64_t> frames_sent_{0};
  std::thread thread_;
};

}  // namespace conelab::rig
