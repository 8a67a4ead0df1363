#include "lab/heartbeats.h"

namespace conelab::lab {

StatusOr<std::unique_ptr<HeartbeatMonitor>> HeartbeatMonitor::Create(uint32_t domain,
                                                                      const std::string& config,
                                                                      dds::Naming naming) {
  std::unique_ptr<HeartbeatMonitor> m(new HeartbeatMonitor());
  StatusOr<std::unique_ptr<dds::Participant>> participant = dds::Participant::Create(domain, config, naming);
  if (!participant.ok()) return participant.status();
  m->participant_ = std::move(*participant);
  StatusOr<std::unique_ptr<dds::ReaderLoop>> loop = dds::ReaderLoop::Create(m->participant_.get(), {dds::Topic::kStatus});
  if (!loop.ok()) return loop.status();
  m->loop_ = std::move(*loop);
  m->thread_ = std::thread([raw = m.get()] { raw->Loop(); });
  return m;
}

HeartbeatMonitor::~HeartbeatMonitor() {
  if (loop_) loop_->Stop();
  if (thread_.joinable()) thread_.join();
  loop_.reset();
  participant_.reset();
}

std::optional<Heartbeat> HeartbeatMonitor::Last(const std::string& rig_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = last_.find(rig_id);
  if (it == last_.end()) return std::nullopt;
  return it->second;
}

void HeartbeatMonitor::Loop() {
  constexpr int kBatch = 64;
  void* samples[kBatch] = {nullptr};
  dds_sample_info_t infos[kBatch];
  const dds_entity_t reader = loop_->reader(0);
  while (!loop_->stopping()) {
    loop_->Wait(DDS_MSECS(500));
    while (!loop_->stopping()) {
      const int32_t n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      const double now = MonotonicS();
      {
        std::lock_guard<std::mutex> lock(mutex_);
        for (int32_t i = 0; i < n; ++i) {
          if (!infos[i].valid_data) continue;
          const auto* s = static_cast<const conelab_dds_RigStatus*>(samples[i]);
          Heartbeat& h = last_[s->rig_id];
          h.received_s = now;
          h.state = s->state;
          h.campaign_id = s->campaign_id;
          h.faults = s->faults;
          h.samples_dropped = s->samples_dropped;
          ++h.count;
          ++received_;
        }
      }
      (void)dds_return_loan(reader, samples, n);
    }
  }
}

}  // namespace conelab::lab
