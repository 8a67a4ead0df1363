// The rig's DDS streams, defined once for the server (publisher) and the clients (subscribers):
// topic names, QoS, and RAII ownership of the Cyclone DDS C entities (a handle is deleted with
// its owner; negative return codes become conelab::Status here, at the boundary).
//
// Topics (types in conelab_stream.idl):
//   conelab_pose    PoseSample   best-effort, keep-last 64     commanded and actual pose, 1 kHz
//   conelab_legs    LegSample    best-effort, keep-last 64     commanded and measured legs, 1 kHz
//   conelab_tilt    TiltSample   best-effort, keep-last 64     device output, 100 Hz
//   conelab_events  Event        reliable, transient-local, keep-last 256
//   conelab_status  RigStatus    reliable, transient-local, keep-last 1   heartbeat, 1 Hz
//   conelab_imu     ImuSample    best-effort, keep-last 64     raw sensor samples, when enabled
//
// With ROS 2's naming (Naming::kRos2, RigConfig.dds.ros2_names) the same streams are the topics
// rt/conelab/pose, rt/conelab/legs, ... (ROS 2's /conelab/pose, ...) of the keyless types
// conelab_msgs::msg::dds_::PoseSample_, ... (conelab_msgs.idl, generated from this IDL; the same
// C layout, so samples are written and read as the conelab::dds structs).
//
// The domain is created with the loopback configuration shipped in deploy/ (embedded at build
// time) unless a configuration is given or CYCLONEDDS_URI is set.
#pragma once

#include <atomic>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "conelab_msgs.h"
#include "conelab_stream.h"
#include "core/common/status.h"

namespace conelab::dds {

enum class Topic { kPose, kLegs, kTilt, kEvents, kStatus, kImu };
// How the streams are named on the wire: conelab's own, or ROS 2's.
enum class Naming { kConelab, kRos2 };

std::string_view TopicName(Topic topic, Naming naming = Naming::kConelab);
// "pose" | "legs" | "tilt" | "events" | "status" | "imu", or a topic's DDS name in either naming
// ("conelab_tilt", "rt/conelab/tilt") or ROS 2's ("/conelab/tilt") -> Topic; a ROS 2 form sets
// *naming to kRos2 (when given). NOT_FOUND otherwise.
StatusOr<Topic> TopicFromName(std::string_view name, Naming* naming = nullptr);
const dds_topic_descriptor_t* TopicDescriptor(Topic topic, Naming naming = Naming::kConelab);

// An owned DDS entity handle.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(other.release()) {}
  Entity& operator=(Entity&& other) noexcept;
  ~Entity();
  dds_entity_t get() const { return handle_; }
  dds_entity_t release();

 private:
  dds_entity_t handle_ = 0;
};

// A participant on `domain`, with the domain created from `config` (an XML string or file://
// URIs; empty: $CYCLONEDDS_URI if set, else the embedded loopback configuration).
class Participant {
 public:
  static StatusOr<std::unique_ptr<Participant>> Create(uint32_t domain, const std::string& config,
                                                       Naming naming = Naming::kConelab);
  ~Participant();
  dds_entity_t get() const { return participant_.get(); }
  Naming naming() const { return naming_; }

  // A writer or reader of `topic` with the topic's QoS.
  StatusOr<Entity> CreateWriter(Topic topic);
  StatusOr<Entity> CreateReader(Topic topic);

 private:
  Participant() = default;
  StatusOr<dds_entity_t> TopicHandle(Topic topic);
  Naming naming_ = Naming::kConelab;
  Entity domain_;
  Entity participant_;
  dds_entity_t topics_[6] = {0, 0, 0, 0, 0, 0};
};

// Readers of some topics and the waitset a reading thread blocks on: woken by data on any of
// them or by Stop (the thread's end), never by a timer alone. Deletes its readers with itself.
class ReaderLoop {
 public:
  static StatusOr<std::unique_ptr<ReaderLoop>> Create(Participant* participant,
                                                      std::initializer_list<Topic> topics);
  dds_entity_t reader(size_t index) const { return readers_[index].get(); }
  size_t size() const { return readers_.size(); }
  // Blocks until data arrives, Stop is called or `timeout` passes.
  void Wait(dds_duration_t timeout) const;
  // Wakes Wait for good; stopping() is true from then on.
  void Stop();
  bool stopping() const { return stopping_.load(); }

 private:
  ReaderLoop() = default;
  std::vector<Entity> readers_;
  Entity waitset_;
  std::atomic<bool> stopping_{false};
};

// The loopback configuration embedded from deploy/cyclonedds-loopback.xml.
const char* LoopbackConfig();

// Copies a string into a fixed-size IDL string field, truncating.
template <size_t N>
void CopyString(char (&field)[N], std::string_view value) {
  const size_t n = value.size() < N - 1 ? value.size() : N - 1;
  for (size_t i = 0; i < n; ++i) field[i] = value[i];
  field[n] = '\0';
}

}  // namespace conelab::dds
