// A TCP connection to an instrument that talks in lines (a GCS controller): connect with a
// timeout, send, read until an answer is complete, every wait bounded. A link that failed (a
// timeout, a reset, a peer that closed) stays failed: its next use is UNAVAILABLE naming the
// first failure, never a stale answer read as a new one.
//
// Not thread-safe: one driver owns it.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "core/common/status.h"

namespace conelab::rig {

class TcpLink {
 public:
  // "HOST:PORT" (an IPv4 address or a name); INVALID_ARGUMENT for a malformed one,
  // UNAVAILABLE when nothing accepts within `timeout_s`.
  static StatusOr<TcpLink> Connect(const std::string& endpoint, double timeout_s);
  TcpLink(TcpLink&& other) noexcept;
  TcpLink& operator=(TcpLink&& other) noexcept;
  ~TcpLink();

  Status Send(std::string_view bytes);
  // Reads until `complete(buffer)` gives the length of a whole answer, returns it and keeps what
  // follows; UNAVAILABLE after `timeout_s` without one (the link is failed from then on).
  StatusOr<std::string> ReadAnswer(const std::function<std::optional<size_t>(std::string_view)>& complete,
                                   double timeout_s, std::string_view what);
  // Bytes that arrived unasked (a late answer): dropped, and how many.
  size_t DiscardPending();
  const std::string& endpoint() const { return endpoint_; }
  bool failed() const { return !failure_.empty(); }

 private:
  TcpLink(int fd, std::string endpoint) : fd_(fd), endpoint_(std::move(endpoint)) {}
  Status Fail(std::string message);
  int fd_ = -1;
  std::string endpoint_;
  std::string buffer_;
  std::string failure_;
};

}  // namespace conelab::rig
