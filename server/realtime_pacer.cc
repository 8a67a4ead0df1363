#include "server/realtime_pacer.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

namespace conelab::server {

RealtimePriority::RealtimePriority(int priority) {
  if (priority <= 0) return;
  pthread_t self = pthread_self();
  if (pthread_getschedparam(self, &old_policy_, &old_param_) != 0) return;
  sched_param param{};
  param.sched_priority = priority;
  const int rc = pthread_setschedparam(self, SCHED_FIFO, &param);
  if (rc == 0) {
    raised_ = true;
    return;
  }
  static std::once_flag warned;
  std::call_once(warned, [rc] {
    spdlog::warn("realtime pacing runs without SCHED_FIFO ({}); servo cycles may slip under load",
                 std::strerror(rc));
  });
}

RealtimePriority::~RealtimePriority() {
  if (raised_) pthread_setschedparam(pthread_self(), old_policy_, &old_param_);
}

void PacingCounters::Record(int64_t lag_ns, int64_t period_ns) {
  cycles_.fetch_add(1, std::memory_order_relaxed);
  if (lag_ns > period_ns) late_cycles_.fetch_add(1, std::memory_order_relaxed);
  int64_t seen = max_lag_ns_.load(std::memory_order_relaxed);
  while (lag_ns > seen && !max_lag_ns_.compare_exchange_weak(seen, lag_ns)) {
  }
}

PacingCounters::Timing PacingCounters::timing() const {
  return {cycles_.load(), late_cycles_.load(), static_cast<double>(max_lag_ns_.load()) * 1e-9};
}

RealtimePacer::RealtimePacer(double servo_rate_hz, PacingCounters* counters)
    : period_ns_(std::llround(1e9 / servo_rate_hz)), counters_(counters) {}

void RealtimePacer::Cycle(double t_s) {
  using Clock = std::chrono::steady_clock;
  const auto rig_time = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t_s));
  if (!started_) {
    wall_start_ = Clock::now() - rig_time;
    started_ = true;
  }
  const auto due = wall_start_ + rig_time;
  const int64_t lag_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - due).count();
  counters_->Record(lag_ns, period_ns_);
  if (lag_ns < 0) std::this_thread::sleep_until(due);
}

}  // namespace conelab::server
