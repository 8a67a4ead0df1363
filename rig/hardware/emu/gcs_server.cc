#include "rig/hardware/emu/gcs_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace conelab::rig {

StatusOr<std::unique_ptr<GcsServer>> GcsServer::Start(const std::string& listen, HexapodEmulatorOptions options) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos) return InvalidArgument("--listen must be HOST:PORT, got '" + listen + "'");
  const std::string host = listen.substr(0, colon) == "localhost" ? "127.0.0.1" : listen.substr(0, colon);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  char* end = nullptr;
  const long port = std::strtol(listen.c_str() + colon + 1, &end, 10);
  if (inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1 || *end != '\0' || port < 0 || port > 65535) {
    return InvalidArgument("--listen must be an IPv4 HOST:PORT, got '" + listen + "'");
  }
  if ((ntohl(address.sin_addr.s_addr) >> 24) != 127) {
    return InvalidArgument("--listen: the emulator listens on loopback only (127.0.0.0/8), got '" + listen + "'");
  }
  address.sin_port = htons(static_cast<uint16_t>(port));
  std::unique_ptr<GcsServer> s(new GcsServer());
  const double rate = options.servo_rate_hz;
  s->emulator_ = std::make_unique<HexapodEmulator>(std::move(options));
  s->listen_fd_ = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  const int one = 1;
  setsockopt(s->listen_fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  if (bind(s->listen_fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 || ::listen(s->listen_fd_, 8) != 0) {
    return Status(StatusCode::kUnavailable, "cannot listen on " + listen + ": " + std::strerror(errno));
  }
  socklen_t len = sizeof address;
  getsockname(s->listen_fd_, reinterpret_cast<sockaddr*>(&address), &len);
  s->port_ = ntohs(address.sin_port);
  s->tick_thread_ = std::thread([raw = s.get(), rate] { raw->TickLoop(rate); });
  s->accept_thread_ = std::thread([raw = s.get()] { raw->AcceptLoop(); });
  return s;
}

GcsServer::~GcsServer() {
  stopping_ = true;
  if (listen_fd_ >= 0) shutdown(listen_fd_, SHUT_RDWR);
  {
    std::lock_guard<std::mutex> lock(clients_mutex_);
    for (const int fd : clients_) shutdown(fd, SHUT_RDWR);
  }
  if (accept_thread_.joinable()) accept_thread_.join();
  for (std::thread& t : threads_) t.join();
  if (tick_thread_.joinable()) tick_thread_.join();
  if (listen_fd_ >= 0) close(listen_fd_);
}

void GcsServer::TickLoop(double servo_rate_hz) {
  using Clock = std::chrono::steady_clock;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / servo_rate_hz));
  auto next = Clock::now();
  while (!stopping_) {
    emulator_->Tick();
    if (emulator_->disconnected()) {
      std::lock_guard<std::mutex> lock(clients_mutex_);
      for (const int fd : clients_) shutdown(fd, SHUT_RDWR);
    }
    next += period;
    // Behind by more than 100 cycles (a stopped process): catch up from now, not in a burst.
    if (Clock::now() - next > 100 * period) next = Clock::now();
    std::this_thread::sleep_until(next);
  }
}

void GcsServer::AcceptLoop() {
  while (!stopping_) {
    pollfd p{listen_fd_, POLLIN, 0};
    if (poll(&p, 1, 100) <= 0) continue;
    const int fd = accept4(listen_fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (fd < 0) continue;
    if (emulator_->disconnected()) {
      close(fd);
      continue;
    }
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    std::lock_guard<std::mutex> lock(clients_mutex_);
    clients_.push_back(fd);
    threads_.emplace_back([this, fd] { Serve(fd); });
  }
}

void GcsServer::Serve(int fd) {
  std::string line;
  char chunk[4096];
  while (!stopping_) {
    const ssize_t got = recv(fd, chunk, sizeof chunk, 0);
    if (got <= 0) break;
    std::string out;
    for (ssize_t k = 0; k < got; ++k) {
      const char c = chunk[k];
      if (line.empty() && (c == gcs::kMotionStatus || c == gcs::kReady || c == gcs::kStopAll)) {
        out += emulator_->ExecuteByte(c);
      } else if (c == '\n') {
        out += emulator_->Execute(line);
        line.clear();
      } else if (line.size() < 4096) {
        line.push_back(c);
      }
    }
    if (!out.empty() && send(fd, out.data(), out.size(), MSG_NOSIGNAL) < 0) break;
  }
  std::lock_guard<std::mutex> lock(clients_mutex_);
  for (auto it = clients_.begin(); it != clients_.end(); ++it) {
    if (*it == fd) {
      clients_.erase(it);
      break;
    }
  }
  close(fd);
}

}  // namespace conelab::rig
