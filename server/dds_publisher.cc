#include "server/dds_publisher.h"

#include <time.h>

#include <chrono>
#include <cmath>
#include <set>

namespace conelab::server {
namespace {
constexpr long kPollPeriodNs = 2000000;  // 2 ms: the live streams' added latency at most
}  // namespace

PiMutex::PiMutex() {
  pthread_mutexattr_t attributes;
  pthread_mutexattr_init(&attributes);
  pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT);
  pthread_mutex_init(&mutex_, &attributes);
  pthread_mutexattr_destroy(&attributes);
}
PiMutex::~PiMutex() { pthread_mutex_destroy(&mutex_); }
void PiMutex::lock() { pthread_mutex_lock(&mutex_); }
void PiMutex::unlock() { pthread_mutex_unlock(&mutex_); }

uint64_t NowNs() {
  return static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count());
}

namespace {

// Another server with the same rig id on the domain would interleave its status and events with
// ours, and a lab scheduler could not tell the rigs apart. Before publishing, listen to the status
// topic (transient-local: a live rig's last heartbeat arrives as soon as its writer is matched)
// and refuse a rig id that is taken. No matched status writer within the discovery wait: free.
Status CheckRigIdIsFree(dds::Participant* participant, uint32_t domain, const std::string& rig_id) {
  StatusOr<dds::Entity> reader = participant->CreateReader(dds::Topic::kStatus);
  if (!reader.ok()) return reader.status();
  const auto start = std::chrono::steady_clock::now();
  auto elapsed_ms = [&] {
    return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::steady_clock::now() -
                                                                 start).count();
  };
  void* samples[16] = {nullptr};
  dds_sample_info_t infos[16];
  std::set<dds_instance_handle_t> heard;  // status writers whose heartbeat has arrived
  while (true) {
    const int32_t n = dds_take(reader->get(), samples, infos, 16, 16);
    for (int32_t i = 0; i < n; ++i) {
      const auto* status = static_cast<const conelab_dds_RigStatus*>(samples[i]);
      if (infos[i].valid_data) heard.insert(infos[i].publication_handle);
      if (infos[i].valid_data && rig_id == status->rig_id) {
        (void)dds_return_loan(reader->get(), samples, n);
        return FailedPrecondition("another conelab-rigd with rig id '" + rig_id +
                                  "' is running on DDS domain " + std::to_string(domain) +
                                  ": rig ids must be unique (use --rig-id or stop the other one)");
      }
    }
    if (n > 0) (void)dds_return_loan(reader->get(), samples, n);
    dds_subscription_matched_status_t subscription{};
    (void)dds_get_subscription_matched_status(reader->get(), &subscription);
    // Every matched writer has told its rig id, none is ours: free.
    if (subscription.current_count > 0 && heard.size() >= subscription.current_count) {
      return Status::Ok();
    }
    // Discovery on loopback takes milliseconds; a matched writer's heartbeat follows at once.
    const long limit_ms = subscription.current_count > 0 ? 1500 : 300;
    if (elapsed_ms() > limit_ms) return Status::Ok();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace

StatusOr<std::unique_ptr<DdsPublisher>> DdsPublisher::Create(uint32_t domain,
                                                             const std::string& config,
                                                             const std::string& rig_id,
                                                             dds::Naming naming,
                                                             size_t queue_capacity) {
  std::unique_ptr<DdsPublisher> p(new DdsPublisher());
  sem_init(&p->ready_, 0, 0);
  p->rig_id_ = rig_id;
  p->capacity_ = queue_capacity;
  p->fast_.slots.resize(queue_capacity);
  p->reliable_.slots.resize(1024);
  StatusOr<std::unique_ptr<dds::Participant>> participant = dds::Participant::Create(domain, config, naming);
  if (!participant.ok()) return participant.status();
  p->participant_ = std::move(*participant);
  CONELAB_RETURN_IF_ERROR(CheckRigIdIsFree(p->participant_.get(), domain, rig_id));
  for (const dds::Topic t : {dds::Topic::kPose, dds::Topic::kLegs, dds::Topic::kTilt,
                             dds::Topic::kEvents, dds::Topic::kStatus, dds::Topic::kImu}) {
    StatusOr<dds::Entity> w = p->participant_->CreateWriter(t);
    if (!w.ok()) return w.status();
    p->writers_[static_cast<size_t>(t)] = std::move(*w);
  }
  p->thread_ = std::thread([raw = p.get()] { raw->Loop(); });
  return p;
}

DdsPublisher::~DdsPublisher() {
  {
    std::lock_guard<PiMutex> lock(mutex_);
    stopping_ = true;
  }
  sem_post(&ready_);
  if (thread_.joinable()) thread_.join();
  for (dds::Entity& w : writers_) w = dds::Entity();
  participant_.reset();
  sem_destroy(&ready_);
}

bool DdsPublisher::Ring::Push(Sample&& s) {
  if (size == slots.size()) return false;
  slots[(head + size) % slots.size()] = std::move(s);
  ++size;
  return true;
}

void DdsPublisher::Ring::TakeInto(std::vector<Sample>* out) {
  out->clear();
  while (size > 0 && out->size() < out->capacity()) {
    out->push_back(std::move(slots[head]));
    head = (head + 1) % slots.size();
    --size;
  }
}

void DdsPublisher::Enqueue(Sample sample, bool reliable) {
  bool wake = false;
  {
    std::lock_guard<PiMutex> lock(mutex_);
    Ring& ring = reliable ? reliable_ : fast_;
    if (!ring.Push(std::move(sample))) {
      dropped_.fetch_add(1);
      return;
    }
    // Stream samples are collected every kPollPeriod by the publisher thread (a wake-up per
    // sample cost a quarter of the server's CPU); events, and a ring half full, wake it at once.
    wake = reliable || ring.size == ring.slots.size() / 2;
  }
  if (wake) sem_post(&ready_);
}

void DdsPublisher::Publish(const conelab_dds_PoseSample& s) { Enqueue(s, false); }
void DdsPublisher::Publish(const conelab_dds_LegSample& s) { Enqueue(s, false); }
void DdsPublisher::Publish(const conelab_dds_TiltSample& s) { Enqueue(s, false); }
void DdsPublisher::Publish(const conelab_dds_ImuSample& s) { Enqueue(s, false); }

namespace {
unsigned long long RigTimeNs(double t_s) {
  return static_cast<unsigned long long>(std::llround(t_s * 1e9));
}
void CopyQuaternion(const Eigen::Quaterniond& q, double out[4]) {
  out[0] = q.w();
  out[1] = q.x();
  out[2] = q.y();
  out[3] = q.z();
}
}  // namespace

void DdsPublisher::PublishCycle(const std::string& campaign_id, int point_index,
                                const rig::CycleSample& s) {
  conelab_dds_PoseSample pose{};
  dds::CopyString(pose.campaign_id, campaign_id);
  pose.point_index = point_index;
  pose.t_ns = RigTimeNs(s.t_s);
  for (int k = 0; k < 3; ++k) {
    pose.commanded_position_m[k] = s.commanded.p_BP_B[k];
    pose.actual_position_m[k] = s.actual.p_BP_B[k];
  }
  CopyQuaternion(s.commanded.q_BP, pose.commanded_quaternion);
  CopyQuaternion(s.actual.q_BP, pose.actual_quaternion);
  Publish(pose);
  conelab_dds_LegSample legs{};
  dds::CopyString(legs.campaign_id, campaign_id);
  legs.point_index = point_index;
  legs.t_ns = pose.t_ns;
  for (int k = 0; k < kLegCount; ++k) {
    legs.commanded_m[k] = s.commanded_legs_m[k];
    legs.measured_m[k] = s.measured_legs_m[k];
  }
  Publish(legs);
}

void DdsPublisher::PublishTilt(const std::string& campaign_id, int point_index,
                               const TiltReading& t, const TiltEstimate& truth) {
  conelab_dds_TiltSample sample{};
  dds::CopyString(sample.campaign_id, campaign_id);
  sample.point_index = point_index;
  sample.t_ns = RigTimeNs(t.t_s);
  sample.roll_rad = t.roll_rad;
  sample.pitch_rad = t.pitch_rad;
  sample.true_roll_rad = truth.roll_rad;
  sample.true_pitch_rad = truth.pitch_rad;
  Publish(sample);
}

void DdsPublisher::PublishImu(const std::string& campaign_id, int point_index, const ImuSample& m) {
  conelab_dds_ImuSample sample{};
  dds::CopyString(sample.campaign_id, campaign_id);
  sample.point_index = point_index;
  sample.t_ns = RigTimeNs(m.t_s);
  for (int k = 0; k < 3; ++k) {
    sample.specific_force_m_s2[k] = m.specific_force_m_s2[k];
    sample.angular_rate_rad_s[k] = m.angular_rate_rad_s[k];
  }
  Publish(sample);
}

void DdsPublisher::PublishEvent(const std::string& campaign_id, int point_index,
                                const std::string& kind, const std::string& detail_json) {
  conelab_dds_Event e{};
  dds::CopyString(e.campaign_id, campaign_id);
  e.point_index = point_index;
  dds::CopyString(e.kind, kind);
  dds::CopyString(e.detail, detail_json);
  Enqueue(e, true);
}

void DdsPublisher::PublishStatus(const std::string& state, const std::string& campaign_id,
                                 int point_index, uint32_t faults) {
  conelab_dds_RigStatus s{};
  dds::CopyString(s.state, state);
  dds::CopyString(s.campaign_id, campaign_id);
  s.point_index = point_index;
  s.faults = faults;
  s.samples_dropped = dropped_.load();
  Enqueue(s, true);
}

void DdsPublisher::Loop() {
  std::vector<Sample> fast, reliable;  // this thread's own buffers, allocated once
  fast.reserve(4096);
  reliable.reserve(256);
  while (true) {
    {
      std::unique_lock<PiMutex> lock(mutex_);
      while (!stopping_ && fast_.size == 0 && reliable_.size == 0) {
        lock.unlock();
        timespec until{};
        clock_gettime(CLOCK_REALTIME, &until);
        until.tv_nsec += kPollPeriodNs;
        if (until.tv_nsec >= 1000000000L) {
          until.tv_sec += 1;
          until.tv_nsec -= 1000000000L;
        }
        (void)sem_timedwait(&ready_, &until);  // a post, the period, or a signal: look again
        lock.lock();
      }
      if (stopping_ && fast_.size == 0 && reliable_.size == 0) return;
      fast_.TakeInto(&fast);
      reliable_.TakeInto(&reliable);
    }
    auto write = [&](auto& sample, dds::Topic topic) {
      dds::CopyString(sample.rig_id, rig_id_);
      sample.stamp_ns = NowNs();
      if (dds_write(writers_[static_cast<size_t>(topic)].get(), &sample) == DDS_RETCODE_OK) {
        published_.fetch_add(1);
      } else {
        dropped_.fetch_add(1);
      }
    };
    for (Sample& s : reliable) {
      if (auto* e = std::get_if<conelab_dds_Event>(&s)) write(*e, dds::Topic::kEvents);
      if (auto* st = std::get_if<conelab_dds_RigStatus>(&s)) write(*st, dds::Topic::kStatus);
    }
    for (Sample& s : fast) {
      if (auto* p = std::get_if<conelab_dds_PoseSample>(&s)) write(*p, dds::Topic::kPose);
      if (auto* l = std::get_if<conelab_dds_LegSample>(&s)) write(*l, dds::Topic::kLegs);
      if (auto* t = std::get_if<conelab_dds_TiltSample>(&s)) write(*t, dds::Topic::kTilt);
      if (auto* m = std::get_if<conelab_dds_ImuSample>(&s)) write(*m, dds::Topic::kImu);
    }
  }
}

}  // namespace conelab::server
