// An emulated C-887-class hexapod controller: GCS 2.0 commands in, answers out, and the digital
// twin's servo legs and kinematics behind them — each servo cycle the commanded pose goes through
// inverse kinematics to the twin's six leg servos, and what POS? reports is the forward
// kinematics of their encoders, as a controller reports its measured pose. For the driver's
// tests and for rigd's hardware backend without hardware (conelab-emu-hexapod).
//
// What it implements and how it reads PI's documentation where that leaves a choice:
// docs/hardware.md. Faults can be injected at a time (KIND@T, T in seconds of emulated time):
//   error:CODE  the next set command from T on fails with CODE
//   unreachable from T, VMO? answers 0 and MOV fails with 7 (position out of limits)
//   following-error  at T a moving platform stops with error 1024 and its servo off
//   stall       from T nothing is answered (a hung controller)
//   disconnect  at T every connection is closed and new ones are refused
//
// Thread-safe: Execute from a connection's thread, Tick from the servo thread.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/common/status.h"
#include "core/kinematics/stewart_geometry.h"
#include "rig/hardware/gcs.h"

namespace conelab::rig {

enum class EmulatorFaultKind { kError, kUnreachable, kFollowingError, kStall, kDisconnect };
struct EmulatorFault {
  EmulatorFaultKind kind = EmulatorFaultKind::kError;
  double at_s = 0.0;
  int code = 0;  // kError
};
// "error:7@2.5", "stall@3": INVALID_ARGUMENT naming the kinds otherwise.
StatusOr<EmulatorFault> ParseEmulatorFault(std::string_view text);

struct HexapodEmulatorOptions {
  StewartGeometry geometry = DefaultGeometry();
  double servo_rate_hz = 1000.0;
  std::string identity = "conelab,C-887 emulator,0,conelab-emu-hexapod";
  double reference_s = 0.5;      // how long FRF keeps the controller busy
  double velocity = 10.0;        // VLS at power-up [mm/s, deg/s]
  double max_velocity = 50.0;    // VLS above it: error 8
  std::vector<EmulatorFault> faults;
};

class HexapodEmulator {
 public:
  explicit HexapodEmulator(HexapodEmulatorOptions options);
  ~HexapodEmulator();

  // One command line as received (without its LF): the answer to send, "" for none (a set
  // command, or a refused query: the error is then in ERR?).
  std::string Execute(std::string_view line);
  // A single-byte command (#5, #7, #24).
  std::string ExecuteByte(char command);
  // One servo cycle of emulated time.
  void Tick();

  double time_s() const;
  bool stalled() const;       // a stall fault is active: the server answers nothing
  bool disconnected() const;  // a disconnect fault is active: the server drops every client

 private:
  class State;
  std::unique_ptr<State> state_;
};

}  // namespace conelab::rig
