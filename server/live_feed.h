// The dashboard's live view from the DDS streams: a participant of its own on the rigs' domain
// (the loopback configuration) reads conelab_pose, conelab_legs and conelab_tilt and keeps each
// rig's latest sample of each, for the HTTP gateway to send to browsers a few times a second
// (server-sent events, /api/live). Reading is all it does: the streams run at the servo rate,
// the browser gets a decimated snapshot.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/common/status.h"
#include "proto/dds/dds_streams.h"

namespace conelab::server {

// One rig's latest state as the streams told it, in the units of the edge (degrees, metres).
struct LiveSnapshot {
  std::string rig_id;
  std::string campaign_id;
  int point_index = -1;
  double pose_t_s = 0.0;           // rig time of the pose sample
  double commanded_rpy_deg[3] = {0, 0, 0};
  double actual_rpy_deg[3] = {0, 0, 0};
  double commanded_position_m[3] = {0, 0, 0};
  double actual_position_m[3] = {0, 0, 0};
  // The legs and tilt as their last samples told them, and the campaign and point those came
  // from: a new run's first pose may arrive before its first tilt.
  std::string legs_campaign_id, tilt_campaign_id;
  int legs_point_index = -1, tilt_point_index = -1;
  double legs_t_s = 0.0;
  double legs_commanded_m[6] = {0, 0, 0, 0, 0, 0};
  double legs_measured_m[6] = {0, 0, 0, 0, 0, 0};
  double tilt_t_s = 0.0;
  double tilt_roll_deg = 0.0, tilt_pitch_deg = 0.0;            // the device's output
  double true_roll_deg = 0.0, true_pitch_deg = 0.0;            // the device's true tilt
  int64_t pose_samples = 0, legs_samples = 0, tilt_samples = 0;  // received since the feed started
  double received_s = 0.0;         // monotonic, the last sample of any topic
};

class LiveFeed {
 public:
  // `naming`: the rigs' (RigConfig.dds.ros2_names / LabConfig.dds).
  static StatusOr<std::unique_ptr<LiveFeed>> Create(uint32_t domain, const std::string& config,
                                                    dds::Naming naming = dds::Naming::kConelab);
  ~LiveFeed();

  // Every rig's latest state (rig_id empty), or one rig's.
  std::map<std::string, LiveSnapshot> Latest(const std::string& rig_id) const;
  // Blocks until a sample newer than `seen` arrives or `timeout_s` passes; the new sequence.
  uint64_t WaitNewer(uint64_t seen, double timeout_s) const;
  uint64_t sequence() const { return sequence_.load(); }

 private:
  LiveFeed() = default;
  void Loop();

  std::unique_ptr<dds::Participant> participant_;
  std::unique_ptr<dds::ReaderLoop> loop_;  // pose, legs, tilt
  std::thread thread_;
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  std::map<std::string, LiveSnapshot> latest_;
  std::atomic<uint64_t> sequence_{0};
};

}  // namespace conelab::server
