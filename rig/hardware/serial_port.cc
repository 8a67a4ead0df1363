#include "rig/hardware/serial_port.h"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace conelab::rig {
namespace {

// termios's name of a baud rate; 0 for one it has none for.
speed_t SpeedOf(int baud) {
  switch (baud) {
    case 1200: return B1200;
    case 2400: return B2400;
    case 4800: return B4800;
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    case 460800: return B460800;
    case 921600: return B921600;
    default: return 0;
  }
}

}  // namespace

Status ValidateSerialSettings(const SerialSettings& s) {
  if (SpeedOf(s.baud) == 0) {
    return InvalidArgument("inclinometer baud must be one of 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, "
                           "230400, 460800, 921600, got " + std::to_string(s.baud));
  }
  if (s.data_bits != 7 && s.data_bits != 8) {
    return InvalidArgument("inclinometer data_bits must be 7 or 8, got " + std::to_string(s.data_bits));
  }
  if (s.parity != 'N' && s.parity != 'E' && s.parity != 'O') {
    return InvalidArgument(std::string("inclinometer parity must be N, E or O, got '") + s.parity + "'");
  }
  if (s.stop_bits != 1 && s.stop_bits != 2) {
    return InvalidArgument("inclinometer stop_bits must be 1 or 2, got " + std::to_string(s.stop_bits));
  }
  return Status::Ok();
}

StatusOr<SerialPort> SerialPort::Open(const std::string& path, const SerialSettings& settings) {
  CONELAB_RETURN_IF_ERROR(ValidateSerialSettings(settings));
  const int fd = open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return Status(StatusCode::kUnavailable, "serial port " + path + ": " + std::strerror(errno));
  termios t{};
  if (tcgetattr(fd, &t) != 0) {
    const int e = errno;
    close(fd);
    return Status(StatusCode::kUnavailable, "serial port " + path + " is no terminal: " + std::strerror(e));
  }
  cfmakeraw(&t);
  cfsetispeed(&t, SpeedOf(settings.baud));
  cfsetospeed(&t, SpeedOf(settings.baud));
  t.c_cflag &= ~static_cast<tcflag_t>(CSIZE | PARENB | PARODD | CSTOPB | CRTSCTS);
  t.c_cflag |= (settings.data_bits == 7 ? CS7 : CS8) | CLOCAL | CREAD;
  if (settings.parity != 'N') t.c_cflag |= PARENB | (settings.parity == 'O' ? PARODD : 0);
  if (settings.stop_bits == 2) t.c_cflag |= CSTOPB;
  t.c_cc[VMIN] = 0;
  t.c_cc[VTIME] = 0;
  if (tcsetattr(fd, TCSANOW, &t) != 0) {
    const int e = errno;
    close(fd);
    return Status(StatusCode::kUnavailable, "serial port " + path + ": " + std::strerror(e));
  }
  tcflush(fd, TCIOFLUSH);  // nothing from before this driver
  return SerialPort(fd, path);
}

SerialPort::SerialPort(SerialPort&& other) noexcept
    : fd_(other.fd_), path_(std::move(other.path_)), failure_(std::move(other.failure_)) {
  other.fd_ = -1;
}

SerialPort& SerialPort::operator=(SerialPort&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = other.fd_;
    path_ = std::move(other.path_);
    failure_ = std::move(other.failure_);
    other.fd_ = -1;
  }
  return *this;
}

SerialPort::~SerialPort() {
  if (fd_ >= 0) close(fd_);
}

Status SerialPort::Fail(const std::string& what) {
  if (failure_.empty()) failure_ = "serial port " + path_ + ": " + what;
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  return Status(StatusCode::kUnavailable, failure_);
}

Status SerialPort::Write(std::string_view bytes) {
  if (!failure_.empty()) return Status(StatusCode::kUnavailable, failure_);
  while (!bytes.empty()) {
    const ssize_t n = ::write(fd_, bytes.data(), bytes.size());
    if (n > 0) {
      bytes.remove_prefix(static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      if (poll(&p, 1, 1000) == 1) continue;
    }
    return Fail(std::string("writing failed (") + std::strerror(errno) + ")");
  }
  return Status::Ok();
}

StatusOr<std::string> SerialPort::Read(double timeout_s, size_t max_bytes) {
  if (!failure_.empty()) return Status(StatusCode::kUnavailable, failure_);
  pollfd p{fd_, POLLIN, 0};
  const int rc = poll(&p, 1, static_cast<int>(timeout_s * 1000));
  if (rc < 0 && errno != EINTR) return Fail(std::string("poll failed (") + std::strerror(errno) + ")");
  if (rc <= 0) return std::string();
  if (p.revents & (POLLHUP | POLLERR)) {
    // A pseudo-terminal whose other side closed (the emulator stopped), a device unplugged.
    if (!(p.revents & POLLIN)) return Fail("the line hung up");
  }
  std::string out(max_bytes, '\0');
  const ssize_t n = ::read(fd_, out.data(), max_bytes);
  if (n < 0 && (errno == EAGAIN || errno == EINTR)) return std::string();
  if (n < 0) return Fail(std::string("reading failed (") + std::strerror(errno) + ")");
  if (n == 0) return Fail("the line hung up");
  out.resize(static_cast<size_t>(n));
  return out;
}

}  // namespace conelab::rig
