// The rigs' DDS heartbeats as labd hears them: one reader of the conelab_status topic
// (RigStatus, 1 Hz from every conelab-rigd on the domain), the last heartbeat of each rig id.
// A rig is alive to the lab while its heartbeat or its gRPC answers are fresh: a rig whose gRPC
// link is cut but which still beats keeps its campaign; a dead or frozen one loses both.
//
// Thread-safe; one thread takes the samples.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/common/status.h"
#include "proto/dds/dds_streams.h"

namespace conelab::lab {

// The lab's clock for liveness: steady seconds (a heartbeat's arrival and a poll's answer are
// compared on it).
inline double MonotonicS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Heartbeat {
  double received_s = -1.0;  // monotonic seconds when the last one arrived
  std::string state;         // the rig's own: idle | running | ...
  std::string campaign_id;   // its rig campaign
  uint32_t faults = 0;
  uint64_t samples_dropped = 0;
  uint64_t count = 0;        // received since the monitor started
};

class HeartbeatMonitor {
 public:
  // A participant on `domain` (`config`: Cyclone XML or file:// URI; empty: $CYCLONEDDS_URI or
  // the built-in loopback configuration) reading conelab_status.
  static StatusOr<std::unique_ptr<HeartbeatMonitor>> Create(uint32_t domain, const std::string& config,
                                                            dds::Naming naming = dds::Naming::kConelab);
  ~HeartbeatMonitor();

  std::optional<Heartbeat> Last(const std::string& rig_id) const;
  uint64_t received() const { return received_; }  // heartbeats taken since the start

 private:
  HeartbeatMonitor() = default;
  void Loop();

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::ReaderLoop> loop_;
  mutable std::mutex mutex_;
  std::map<std::string, Heartbeat> last_;
  std::atomic<uint64_t> received_{0};
  std::thread thread_;
};

}  // namespace conelab::lab
