#include "proto/dds/dds_streams.h"

#include <cstdlib>
#include <iterator>

#include "dds_loopback_config.h"

namespace conelab::dds {
namespace {

Status DdsError(dds_return_t rc, std::string_view what) {
  return Status(StatusCode::kUnavailable,
                "dds: " + std::string(what) + ": " + dds_strretcode(rc));
}

bool Reliable(Topic t) { return t == Topic::kEvents || t == Topic::kStatus; }

dds_qos_t* QosFor(Topic t) {
  dds_qos_t* qos = dds_create_qos();
  if (Reliable(t)) {
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
    dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
    const int32_t depth = t == Topic::kStatus ? 1 : 256;
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, depth);
    // What a transient-local writer keeps for late joiners comes from the durability-service
    // QoS in Cyclone (default: keep-last 1), not from the history: the same depth.
    dds_qset_durability_service(qos, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                                DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 64);
  }
  return qos;
}

}  // namespace

// The ROS 2 types are the conelab types under other names: the same C structs, member for member.
#define CONELAB_SAME_LAYOUT(conelab_type, ros2_type)                                        \
  static_assert(sizeof(conelab_type) == sizeof(ros2_type) &&                                \
                    alignof(conelab_type) == alignof(ros2_type),                            \
                #ros2_type " must have " #conelab_type "'s layout");
CONELAB_SAME_LAYOUT(conelab_dds_PoseSample, conelab_msgs_msg_dds__PoseSample_)
CONELAB_SAME_LAYOUT(conelab_dds_LegSample, conelab_msgs_msg_dds__LegSample_)
CONELAB_SAME_LAYOUT(conelab_dds_TiltSample, conelab_msgs_msg_dds__TiltSample_)
CONELAB_SAME_LAYOUT(conelab_dds_Event, conelab_msgs_msg_dds__Event_)
CONELAB_SAME_LAYOUT(conelab_dds_RigStatus, conelab_msgs_msg_dds__RigStatus_)
CONELAB_SAME_LAYOUT(conelab_dds_ImuSample, conelab_msgs_msg_dds__ImuSample_)
#undef CONELAB_SAME_LAYOUT

std::string_view TopicName(Topic t, Naming naming) {
  if (naming == Naming::kRos2) {
    switch (t) {
      case Topic::kPose: return "rt/conelab/pose";
      case Topic::kLegs: return "rt/conelab/legs";
      case Topic::kTilt: return "rt/conelab/tilt";
      case Topic::kEvents: return "rt/conelab/events";
      case Topic::kStatus: return "rt/conelab/status";
      case Topic::kImu: return "rt/conelab/imu";
    }
    return "";
  }
  switch (t) {
    case Topic::kPose: return "conelab_pose";
    case Topic::kLegs: return "conelab_legs";
    case Topic::kTilt: return "conelab_tilt";
    case Topic::kEvents: return "conelab_events";
    case Topic::kStatus: return "conelab_status";
    case Topic::kImu: return "conelab_imu";
  }
  return "";
}

StatusOr<Topic> TopicFromName(std::string_view name, Naming* naming) {
  constexpr Topic kAll[] = {Topic::kPose, Topic::kLegs, Topic::kTilt, Topic::kEvents, Topic::kStatus, Topic::kImu};
  constexpr std::string_view kShort[] = {"pose", "legs", "tilt", "events", "status", "imu"};
  for (size_t i = 0; i < std::size(kAll); ++i) {
    const std::string_view ros2 = TopicName(kAll[i], Naming::kRos2);  // "rt/conelab/tilt"
    if (name == kShort[i] || name == TopicName(kAll[i], Naming::kConelab)) return kAll[i];
    if (name == ros2 || name == ros2.substr(2)) {  // ROS 2 writes it "/conelab/tilt"
      if (naming != nullptr) *naming = Naming::kRos2;
      return kAll[i];
    }
  }
  return NotFound("unknown topic '" + std::string(name) +
                  "' (topics: pose, legs, tilt, events, status, imu; also as conelab_tilt, /conelab/tilt, "
                  "rt/conelab/tilt)");
}

const dds_topic_descriptor_t* TopicDescriptor(Topic t, Naming naming) {
  if (naming == Naming::kRos2) {
    switch (t) {
      case Topic::kPose: return &conelab_msgs_msg_dds__PoseSample__desc;
      case Topic::kLegs: return &conelab_msgs_msg_dds__LegSample__desc;
      case Topic::kTilt: return &conelab_msgs_msg_dds__TiltSample__desc;
      case Topic::kEvents: return &conelab_msgs_msg_dds__Event__desc;
      case Topic::kStatus: return &conelab_msgs_msg_dds__RigStatus__desc;
      case Topic::kImu: return &conelab_msgs_msg_dds__ImuSample__desc;
    }
    return nullptr;
  }
  switch (t) {
    case Topic::kPose: return &conelab_dds_PoseSample_desc;
    case Topic::kLegs: return &conelab_dds_LegSample_desc;
    case Topic::kTilt: return &conelab_dds_TiltSample_desc;
    case Topic::kEvents: return &conelab_dds_Event_desc;
    case Topic::kStatus: return &conelab_dds_RigStatus_desc;
    case Topic::kImu: return &conelab_dds_ImuSample_desc;
  }
  return nullptr;
}

const char* LoopbackConfig() { return kLoopbackConfigXml; }

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = other.release();
  }
  return *this;
}

Entity::~Entity() {
  if (handle_ > 0) dds_delete(handle_);
}

dds_entity_t Entity::release() {
  const dds_entity_t h = handle_;
  handle_ = 0;
  return h;
}

StatusOr<std::unique_ptr<ReaderLoop>> ReaderLoop::Create(Participant* participant,
                                                          std::initializer_list<Topic> topics) {
  std::unique_ptr<ReaderLoop> loop(new ReaderLoop());
  const dds_entity_t waitset = dds_create_waitset(participant->get());
  if (waitset < 0) return Internal(std::string("dds_create_waitset: ") + dds_strretcode(waitset));
  loop->waitset_ = Entity(waitset);
  for (const Topic topic : topics) {
    StatusOr<Entity> reader = participant->CreateReader(topic);
    if (!reader.ok()) return reader.status();
    const dds_entity_t readable = dds_create_readcondition(reader->get(), DDS_ANY_STATE);
    if (readable < 0) return Internal(std::string("dds_create_readcondition: ") + dds_strretcode(readable));
    if (const dds_return_t rc = dds_waitset_attach(waitset, readable, 0); rc < 0) {
      return Internal(std::string("dds_waitset_attach: ") + dds_strretcode(rc));
    }
    loop->readers_.push_back(std::move(*reader));
  }
  return loop;
}

void ReaderLoop::Wait(dds_duration_t timeout) const {
  (void)dds_waitset_wait(waitset_.get(), nullptr, 0, timeout);
}

void ReaderLoop::Stop() {
  stopping_ = true;
  if (waitset_.get() > 0) (void)dds_waitset_set_trigger(waitset_.get(), true);
}

StatusOr<std::unique_ptr<Participant>> Participant::Create(uint32_t domain, const std::string& config,
                                                          Naming naming) {
  std::string effective = config;
  if (effective.empty()) {
    const char* env = std::getenv("CYCLONEDDS_URI");
    effective = env != nullptr && *env ? env : LoopbackConfig();
  }
  std::unique_ptr<Participant> p(new Participant());
  p->naming_ = naming;
  const dds_entity_t d = dds_create_domain(domain, effective.c_str());
  // PRECONDITION_NOT_MET: the domain exists already in this process (another participant):
  // then it has its configuration and the participant joins it.
  if (d < 0 && d != DDS_RETCODE_PRECONDITION_NOT_MET) return DdsError(d, "create domain");
  if (d > 0) p->domain_ = Entity(d);
  const dds_entity_t participant = dds_create_participant(domain, nullptr, nullptr);
  if (participant < 0) return DdsError(participant, "create participant");
  p->participant_ = Entity(participant);
  return p;
}

Participant::~Participant() {
  // Deleting the participant deletes its topics, readers and writers; then the domain.
  participant_ = Entity();
  domain_ = Entity();
}

StatusOr<dds_entity_t> Participant::TopicHandle(Topic t) {
  const size_t i = static_cast<size_t>(t);
  if (topics_[i] > 0) return topics_[i];
  const std::string name(TopicName(t, naming_));
  const dds_entity_t topic =
      dds_create_topic(participant_.get(), TopicDescriptor(t, naming_), name.c_str(), nullptr, nullptr);
  if (topic < 0) return DdsError(topic, "create topic " + name);
  topics_[i] = topic;
  return topic;
}

StatusOr<Entity> Participant::CreateWriter(Topic t) {
  StatusOr<dds_entity_t> topic = TopicHandle(t);
  if (!topic.ok()) return topic.status();
  dds_qos_t* qos = QosFor(t);
  const dds_entity_t w = dds_create_writer(participant_.get(), *topic, qos, nullptr);
  dds_delete_qos(qos);
  if (w < 0) return DdsError(w, "create writer");
  return Entity(w);
}

StatusOr<Entity> Participant::CreateReader(Topic t) {
  StatusOr<dds_entity_t> topic = TopicHandle(t);
  if (!topic.ok()) return topic.status();
  dds_qos_t* qos = QosFor(t);
  if (!Reliable(t)) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 4096);
  // ROS 2's topics are keyless: one history for every rig's heartbeats, not one per rig.
  if (t == Topic::kStatus && naming_ == Naming::kRos2) dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 256);
  const dds_entity_t r = dds_create_reader(participant_.get(), *topic, qos, nullptr);
  dds_delete_qos(qos);
  if (r < 0) return DdsError(r, "create reader");
  return Entity(r);
}

}  // namespace conelab::dds
