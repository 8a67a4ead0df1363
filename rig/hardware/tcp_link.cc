#include "rig/hardware/tcp_link.h"

#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace conelab::rig {
namespace {

using Clock = std::chrono::steady_clock;

int MillisecondsLeft(Clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
  return left > 0 ? static_cast<int>(left) : 0;
}

Clock::time_point After(double seconds) {
  return Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(seconds));
}

}  // namespace

StatusOr<TcpLink> TcpLink::Connect(const std::string& endpoint, double timeout_s) {
  const size_t colon = endpoint.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == endpoint.size()) {
    return InvalidArgument("instrument endpoint must be HOST:PORT, got '" + endpoint + "'");
  }
  const std::string host = endpoint.substr(0, colon), port = endpoint.substr(colon + 1);
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* found = nullptr;
  if (const int rc = getaddrinfo(host.c_str(), port.c_str(), &hints, &found); rc != 0) {
    return Status(StatusCode::kUnavailable, "instrument " + endpoint + ": " + gai_strerror(rc));
  }
  const int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC | SOCK_NONBLOCK, 0);
  if (fd < 0) {
    freeaddrinfo(found);
    return Status(StatusCode::kUnavailable, std::string("socket: ") + std::strerror(errno));
  }
  int rc = connect(fd, found->ai_addr, found->ai_addrlen);
  freeaddrinfo(found);
  if (rc != 0 && errno == EINPROGRESS) {
    pollfd p{fd, POLLOUT, 0};
    rc = poll(&p, 1, MillisecondsLeft(After(timeout_s)));
    int error = 0;
    socklen_t len = sizeof error;
    if (rc == 1) getsockopt(fd, SOL_SOCKET, SO_ERROR, &error, &len);
    if (rc != 1 || error != 0) {
      close(fd);
      return Status(StatusCode::kUnavailable, "instrument " + endpoint + ": " +
                                                  (rc == 0 ? "no connection within the timeout" : std::strerror(error)));
    }
  } else if (rc != 0) {
    const int error = errno;
    close(fd);
    return Status(StatusCode::kUnavailable, "instrument " + endpoint + ": " + std::strerror(error));
  }
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);  // a command is one small packet
  return TcpLink(fd, endpoint);
}

TcpLink::TcpLink(TcpLink&& other) noexcept
    : fd_(other.fd_), endpoint_(std::move(other.endpoint_)), buffer_(std::move(other.buffer_)),
      failure_(std::move(other.failure_)) {
  other.fd_ = -1;
}

TcpLink& TcpLink::operator=(TcpLink&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) close(fd_);
    fd_ = other.fd_;
    endpoint_ = std::move(other.endpoint_);
    buffer_ = std::move(other.buffer_);
    failure_ = std::move(other.failure_);
    other.fd_ = -1;
  }
  return *this;
}

TcpLink::~TcpLink() {
  if (fd_ >= 0) close(fd_);
}

Status TcpLink::Fail(std::string message) {
  if (failure_.empty()) failure_ = std::move(message);
  if (fd_ >= 0) {
    close(fd_);
    fd_ = -1;
  }
  return Status(StatusCode::kUnavailable, failure_);
}

Status TcpLink::Send(std::string_view bytes) {
  if (failed()) return Status(StatusCode::kUnavailable, failure_);
  while (!bytes.empty()) {
    const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    if (n > 0) {
      bytes.remove_prefix(static_cast<size_t>(n));
      continue;
    }
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) {
      pollfd p{fd_, POLLOUT, 0};
      if (poll(&p, 1, 1000) == 1) continue;
    }
    return Fail("instrument " + endpoint_ + ": sending failed (" + std::strerror(errno) + ")");
  }
  return Status::Ok();
}

StatusOr<std::string> TcpLink::ReadAnswer(const std::function<std::optional<size_t>(std::string_view)>& complete,
                                          double timeout_s, std::string_view what) {
  if (failed()) return Status(StatusCode::kUnavailable, failure_);
  const Clock::time_point deadline = After(timeout_s);
  while (true) {
    if (const std::optional<size_t> n = complete(buffer_)) {
      std::string answer = buffer_.substr(0, *n);
      buffer_.erase(0, *n);
      return answer;
    }
    const int wait_ms = MillisecondsLeft(deadline);
    pollfd p{fd_, POLLIN, 0};
    const int rc = wait_ms > 0 ? poll(&p, 1, wait_ms) : 0;
    if (rc == 0) {
      return Fail("instrument " + endpoint_ + ": no answer to " + std::string(what) + " within " +
                  std::to_string(static_cast<int>(timeout_s * 1000)) + " ms");
    }
    if (rc < 0 && errno == EINTR) continue;
    char chunk[4096];
    const ssize_t got = recv(fd_, chunk, sizeof chunk, 0);
    if (got > 0) {
      buffer_.append(chunk, static_cast<size_t>(got));
      if (buffer_.size() > (1u << 24)) return Fail("instrument " + endpoint_ + ": answer larger than 16 MiB");
      continue;
    }
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) continue;
    return Fail("instrument " + endpoint_ + (got == 0 ? ": the controller closed the connection"
                                                     : ": receiving failed (" + std::string(std::strerror(errno)) + ")"));
  }
}

size_t TcpLink::DiscardPending() {
  if (failed()) return 0;
  size_t dropped = buffer_.size();
  buffer_.clear();
  char chunk[4096];
  while (true) {
    const ssize_t got = recv(fd_, chunk, sizeof chunk, MSG_DONTWAIT);
    if (got <= 0) break;
    dropped += static_cast<size_t>(got);
  }
  return dropped;
}

}  // namespace conelab::rig
