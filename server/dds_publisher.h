// Publishes the rig's live streams on DDS (proto/dds/dds_streams.h) from a thread of its own:
// the rig hands samples over through bounded queues and never waits. When a queue is full the
// sample is dropped and counted — a slow or absent subscriber costs the rig nothing. Events and
// the status heartbeat have their own queue, so high-rate samples never crowd them out.
//
// Thread-safe: Publish* may be called from any thread.
#pragma once

#include <pthread.h>
#include <semaphore.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "proto/dds/dds_streams.h"
#include "rig/point_runner.h"

namespace conelab::server {

// A mutex with priority inheritance (PTHREAD_PRIO_INHERIT); BasicLockable.
class PiMutex {
 public:
  PiMutex();
  ~PiMutex();
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock();
  void unlock();

 private:
  pthread_mutex_t mutex_;
};

class DdsPublisher {
 public:
  // `naming`: conelab's topic and type names, or ROS 2's (RigConfig.dds.ros2_names).
  static StatusOr<std::unique_ptr<DdsPublisher>> Create(uint32_t domain, const std::string& config,
                                                        const std::string& rig_id,
                                                        dds::Naming naming = dds::Naming::kConelab,
                                                        size_t queue_capacity = 1 << 16);
  ~DdsPublisher();

  // Fill everything but the rig id and stamp_ns, which the publisher sets.
  void Publish(const conelab_dds_PoseSample& sample);
  void Publish(const conelab_dds_LegSample& sample);
  void Publish(const conelab_dds_TiltSample& sample);
  void Publish(const conelab_dds_ImuSample& sample);
  // A run's samples, marshalled here: a servo cycle's pose and legs, a tilt reading, a raw IMU
  // sample (rig time t_s becomes t_ns).
  void PublishCycle(const std::string& campaign_id, int point_index, const rig::CycleSample& s);
  // `truth`: the sensor frame's tilt from the platform's actual pose and the mount.
  void PublishTilt(const std::string& campaign_id, int point_index, const TiltReading& t,
                   const TiltEstimate& truth);
  void PublishImu(const std::string& campaign_id, int point_index, const ImuSample& m);
  void PublishEvent(const std::string& campaign_id, int point_index, const std::string& kind,
                    const std::string& detail_json);
  void PublishStatus(const std::string& state, const std::string& campaign_id, int point_index,
                     uint32_t faults);

  uint64_t dropped() const { return dropped_.load(); }
  uint64_t published() const { return published_.load(); }

 private:
  DdsPublisher() = default;
  using Sample = std::variant<conelab_dds_PoseSample, conelab_dds_LegSample, conelab_dds_TiltSample,
                              conelab_dds_Event, conelab_dds_RigStatus, conelab_dds_ImuSample>;
  void Enqueue(Sample sample, bool reliable);
  void Loop();

  std::string rig_id_;
  std::unique_ptr<dds::Participant> participant_;
  dds::Entity writers_[6];
  size_t capacity_ = 0;
  // Priority-inheriting: the servo loop (SCHED_FIFO in realtime pacing) enqueues every cycle
  // and must never wait behind a preempted normal-priority holder.
  // The queues are rings allocated once: the servo loop never allocates here, and the publisher
  // thread never frees what the servo loop allocated (a cross-thread free takes the allocating
  // thread's malloc arena lock — a priority inversion measured at up to 20 ms).
  struct Ring {
    std::vector<Sample> slots;
    size_t head = 0, size = 0;
    bool Push(Sample&& s);
    // Moves up to `out.capacity()` samples to `out` (cleared first).
    void TakeInto(std::vector<Sample>* out);
  };
  PiMutex mutex_;
  // Wakes the publisher thread for events and a half-full ring (stream samples are collected
  // every 2 ms). A semaphore, not a condition variable: sem_post never blocks, while notifying a
  // condition_variable_any takes its internal (non-inheriting) mutex, which a preempted waiter
  // may hold.
  sem_t ready_;
  Ring fast_, reliable_;
  bool stopping_ = false;
  std::atomic<uint64_t> dropped_{0}, published_{0};
  std::thread thread_;
};

// Nanoseconds of CLOCK_REALTIME.
uint64_t NowNs();

}  // namespace conelab::server
