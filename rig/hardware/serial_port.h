// A serial port (termios) in raw mode with its framing from configuration: baud, data bits,
// parity, stop bits. Reads never block longer than asked; a port that fails stays failed.
// Works on a pseudo-terminal too (the inclinometer emulator's), where the line settings are
// accepted and have no effect.
//
// Not thread-safe: one driver owns it.
#pragma once

#include <string>
#include <string_view>

#include "core/common/status.h"

namespace conelab::rig {

struct SerialSettings {
  int baud = 9600;  // 1200 ... 921600 (the rates termios names)
  int data_bits = 8;  // 7 or 8
  char parity = 'N';  // 'N' none, 'E' even, 'O' odd
  int stop_bits = 1;  // 1 or 2
};
// INVALID_ARGUMENT naming the field and what it may be.
Status ValidateSerialSettings(const SerialSettings& settings);

class SerialPort {
 public:
  static StatusOr<SerialPort> Open(const std::string& path, const SerialSettings& settings);
  SerialPort(SerialPort&& other) noexcept;
  SerialPort& operator=(SerialPort&& other) noexcept;
  ~SerialPort();

  Status Write(std::string_view bytes);
  // What arrives within `timeout_s` (at most `max_bytes`; "" when nothing did).
  StatusOr<std::string> Read(double timeout_s, size_t max_bytes = 4096);
  const std::string& path() const { return path_; }

 private:
  SerialPort(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  Status Fail(const std::string& what);
  int fd_ = -1;
  std::string path_;
  std::string failure_;
};

}  // namespace conelab::rig
