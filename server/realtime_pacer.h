// Realtime pacing of a campaign on a rig whose clock is simulated: the rig's clock follows the
// wall clock, as a physical rig's does. The pacer waits for each servo cycle's moment and counts
// the cycles that came more than one servo period late (the servo loop slipped); the counters
// accumulate over the server's life (RigCounters).
//
// RealtimePriority raises the calling thread to SCHED_FIFO for its scope, as a physical rig's
// servo loop runs, so that gRPC and DDS work never delays a servo cycle. The thread sleeps every
// cycle, so it cannot starve the machine. Without the privilege (CAP_SYS_NICE) it warns once and
// runs at normal priority.
#pragma once

#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdint>

namespace conelab::server {

class RealtimePriority {
 public:
  explicit RealtimePriority(int priority);  // 0: no change
  ~RealtimePriority();
  RealtimePriority(const RealtimePriority&) = delete;
  RealtimePriority& operator=(const RealtimePriority&) = delete;

 private:
  bool raised_ = false;
  int old_policy_ = SCHED_OTHER;
  sched_param old_param_{};
};

// Counters of every paced cycle since the server started. Thread-safe.
class PacingCounters {
 public:
  struct Timing {
    int64_t cycles = 0;
    int64_t late_cycles = 0;
    double max_lag_s = 0.0;
  };
  void Record(int64_t lag_ns, int64_t period_ns);
  Timing timing() const;

 private:
  std::atomic<int64_t> cycles_{0}, late_cycles_{0}, max_lag_ns_{0};
};

// Paces one run: Cycle(t_s) returns at the wall-clock moment of rig time t_s. The rig's clock
// starts with the run's first cycle (building and warming up a twin before it is not motion).
class RealtimePacer {
 public:
  RealtimePacer(double servo_rate_hz, PacingCounters* counters);
  void Cycle(double t_s);

 private:
  int64_t period_ns_;
  PacingCounters* counters_;
  bool started_ = false;
  std::chrono::steady_clock::time_point wall_start_;
};

}  // namespace conelab::server
