#include "server/live_feed.h"

#include <chrono>
#include <cmath>

#include <Eigen/Geometry>

#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::server {
namespace {

double NowS() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void RollPitchYawDeg(const double q[4], double out[3]) {
  Eigen::Quaterniond quaternion(q[0], q[1], q[2], q[3]);
  if (!(quaternion.norm() > 0.0)) {
    out[0] = out[1] = out[2] = 0.0;
    return;
  }
  const EulerZyx e = EulerZyxFromQuaternion(quaternion.normalized());
  out[0] = RadToDeg(e.roll_rad);
  out[1] = RadToDeg(e.pitch_rad);
  out[2] = RadToDeg(e.yaw_rad);
}

}  // namespace

StatusOr<std::unique_ptr<LiveFeed>> LiveFeed::Create(uint32_t domain, const std::string& config,
                                                     dds::Naming naming) {
  std::unique_ptr<LiveFeed> f(new LiveFeed());
  StatusOr<std::unique_ptr<dds::Participant>> participant = dds::Participant::Create(domain, config, naming);
  if (!participant.ok()) return participant.status();
  f->participant_ = std::move(*participant);
  StatusOr<std::unique_ptr<dds::ReaderLoop>> loop =
      dds::ReaderLoop::Create(f->participant_.get(), {dds::Topic::kPose, dds::Topic::kLegs, dds::Topic::kTilt});
  if (!loop.ok()) return loop.status();
  f->loop_ = std::move(*loop);
  f->thread_ = std::thread([raw = f.get()] { raw->Loop(); });
  return f;
}

LiveFeed::~LiveFeed() {
  if (loop_) loop_->Stop();
  if (thread_.joinable()) thread_.join();
  changed_.notify_all();
  loop_.reset();
  participant_.reset();
}

std::map<std::string, LiveSnapshot> LiveFeed::Latest(const std::string& rig_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (rig_id.empty()) return latest_;
  std::map<std::string, LiveSnapshot> one;
  const auto it = latest_.find(rig_id);
  if (it != latest_.end()) one.insert(*it);
  return one;
}

uint64_t LiveFeed::WaitNewer(uint64_t seen, double timeout_s) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                    [&] { return sequence_.load() != seen || loop_->stopping(); });
  return sequence_.load();
}

void LiveFeed::Loop() {
  constexpr int kBatch = 64;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t infos[kBatch];
  while (!loop_->stopping()) {
    loop_->Wait(DDS_MSECS(500));
    bool any = false;
    for (int topic = 0; topic < 3 && !loop_->stopping(); ++topic) {
      const dds_entity_t reader = loop_->reader(static_cast<size_t>(topic));
      while (!loop_->stopping()) {
        const int32_t n = dds_take(reader, samples, infos, kBatch, kBatch);
        if (n <= 0) break;
        const double now = NowS();
        {
          std::lock_guard<std::mutex> lock(mutex_);
          for (int32_t i = 0; i < n; ++i) {
            if (!infos[i].valid_data) continue;
            any = true;
            // Each topic's samples of one batch: only the last one of each rig matters to the
            // view, but every one is counted.
            if (topic == 0) {
              const auto* s = static_cast<const conelab_dds_PoseSample*>(samples[i]);
              LiveSnapshot& l = latest_[s->rig_id];
              l.rig_id = s->rig_id;
              l.campaign_id = s->campaign_id;
              l.point_index = s->point_index;
              l.pose_t_s = static_cast<double>(s->t_ns) * 1e-9;
              RollPitchYawDeg(s->commanded_quaternion, l.commanded_rpy_deg);
              RollPitchYawDeg(s->actual_quaternion, l.actual_rpy_deg);
              for (int k = 0; k < 3; ++k) {
                l.commanded_position_m[k] = s->commanded_position_m[k];
                l.actual_position_m[k] = s->actual_position_m[k];
              }
              ++l.pose_samples;
              l.received_s = now;
            } else if (topic == 1) {
              const auto* s = static_cast<const conelab_dds_LegSample*>(samples[i]);
              LiveSnapshot& l = latest_[s->rig_id];
              l.rig_id = s->rig_id;
              l.legs_campaign_id = s->campaign_id;
              l.legs_point_index = s->point_index;
              l.legs_t_s = static_cast<double>(s->t_ns) * 1e-9;
              for (int k = 0; k < 6; ++k) {
                l.legs_commanded_m[k] = s->commanded_m[k];
                l.legs_measured_m[k] = s->measured_m[k];
              }
              ++l.legs_samples;
              l.received_s = now;
            } else {
              const auto* s = static_cast<const conelab_dds_TiltSample*>(samples[i]);
              LiveSnapshot& l = latest_[s->rig_id];
              l.rig_id = s->rig_id;
              l.tilt_campaign_id = s->campaign_id;
              l.tilt_point_index = s->point_index;
              l.tilt_t_s = static_cast<double>(s->t_ns) * 1e-9;
              l.tilt_roll_deg = RadToDeg(s->roll_rad);
              l.tilt_pitch_deg = RadToDeg(s->pitch_rad);
              l.true_roll_deg = RadToDeg(s->true_roll_rad);
              l.true_pitch_deg = RadToDeg(s->true_pitch_rad);
              ++l.tilt_samples;
              l.received_s = now;
            }
          }
        }
        (void)dds_return_loan(reader, samples, n);
      }
    }
    if (any) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        sequence_.fetch_add(1);
      }
      changed_.notify_all();
    }
  }
}

}  // namespace conelab::server
