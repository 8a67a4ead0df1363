#include "server/campaign_events.h"

#include <chrono>
#include <vector>

#include <spdlog/spdlog.h>

#include "core/common/format.h"
#include "proto/convert/results_convert.h"

namespace conelab::server {
namespace {
double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
std::string ReplicateJson(int replicate) {
  return "{\"replicate\": " + std::to_string(replicate) + "}";
}
}  // namespace

// ---- EventQueue ----

void EventQueue::Push(const v1::CampaignEvent& event) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) return;
    if (events_.size() >= capacity_) {
      overflowed_ = true;  // the watcher is cut off; what it has not read is dropped
      closed_ = true;
      events_.clear();
    } else {
      events_.push_back(event);
    }
  }
  cv_.notify_all();
}

bool EventQueue::overflowed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return overflowed_;
}

bool EventQueue::Pop(v1::CampaignEvent* event, int timeout_ms) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!cv_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                    [&] { return !events_.empty() || closed_; })) {
    return false;
  }
  if (events_.empty()) return false;
  *event = std::move(events_.front());
  events_.pop_front();
  return true;
}

void EventQueue::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  cv_.notify_all();
}

bool EventQueue::closed() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_ && events_.empty();
}

// ---- Watchers ----

void Watchers::Add(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue) {
  std::lock_guard<std::mutex> lock(mutex_);
  queues_.emplace(campaign_id, queue);
}

void Watchers::Remove(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto [begin, end] = queues_.equal_range(campaign_id);
  for (auto it = begin; it != end; ++it) {
    if (it->second.lock() == queue) {
      queues_.erase(it);
      return;
    }
  }
}

void Watchers::Broadcast(const std::string& campaign_id, const v1::CampaignEvent& event_in) {
  v1::CampaignEvent event = event_in;
  event.set_campaign_id(campaign_id);
  event.set_rig_id(rig_id_);
  event.set_stamp_unix_s(NowUnix());
  std::vector<std::shared_ptr<EventQueue>> targets;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto [begin, end] = queues_.equal_range(campaign_id);
    for (auto it = begin; it != end;) {
      if (auto q = it->second.lock()) {
        targets.push_back(std::move(q));
        ++it;
      } else {
        it = queues_.erase(it);
      }
    }
  }
  for (const auto& q : targets) {
    q->Push(event);
    if (event.has_campaign_finished()) q->Close();
  }
}

// ---- CampaignEvents ----

void CampaignEvents::Started() {
  spdlog::info("campaign {} running", id_);
  dds_->PublishEvent(id_, -1, "campaign_started", "{}");
}

void CampaignEvents::RunStarted(int point_index, int replicate, int runs_done, int runs_total) {
  v1::CampaignEvent e;
  e.set_runs_done(runs_done);
  e.set_runs_total(runs_total);
  e.mutable_point_started()->set_point_index(point_index);
  e.mutable_point_started()->set_replicate(replicate);
  spdlog::info("campaign {} point {} replicate {} started ({} of {} runs done)", id_, point_index,
               replicate, runs_done, runs_total);
  watchers_->Broadcast(id_, e);
  dds_->PublishEvent(id_, point_index, "point_started", ReplicateJson(replicate));
}

void CampaignEvents::RunFinished(int point_index, int replicate, int runs_done, int runs_total,
                                 const std::vector<v1::AxisResult>& axes) {
  v1::CampaignEvent e;
  e.set_runs_done(runs_done);
  e.set_runs_total(runs_total);
  v1::PointFinished* f = e.mutable_point_finished();
  f->set_point_index(point_index);
  f->set_replicate(replicate);
  std::string figures;
  for (const v1::AxisResult& a : axes) {
    *f->add_axes() = a;
    figures += ", " + a.axis() + " S " + FormatFixed(a.sensitivity_db(), 3) + " dB phase " +
               FormatFixed(a.phase_deg(), 2) + " deg";
  }
  spdlog::info("campaign {} point {} replicate {} finished ({} of {} runs done){}", id_, point_index,
               replicate, runs_done, runs_total, figures);
  watchers_->Broadcast(id_, e);
  dds_->PublishEvent(id_, point_index, "point_finished", ReplicateJson(replicate));
}

void CampaignEvents::Fault(int point_index) {
  spdlog::error("campaign {} point {}: the watchdog stopped the platform", id_, point_index);
  dds_->PublishEvent(id_, point_index, "fault", "{}");
  dds_->PublishStatus("fault", id_, point_index, 1u);
}

void CampaignEvents::StorageError(int point_index) {
  spdlog::error("campaign {} point {}: the store refused the run", id_, point_index);
  dds_->PublishEvent(id_, point_index, "storage_error", "{}");
}

void CampaignEvents::Queued() { dds_->PublishEvent(id_, -1, "campaign_queued", "{}"); }

void CampaignEvents::Ended(const v1::Campaign& c) {
  const bool queued = c.state() == v1::CAMPAIGN_STATE_QUEUED;
  const spdlog::level::level_enum level =
      c.state() == v1::CAMPAIGN_STATE_FAILED ? spdlog::level::warn : spdlog::level::info;
  spdlog::log(level, "campaign {} {} ({} of {} runs done){}{}", id_,
              queued ? "back in the queue" : CampaignStateWord(c.state()), c.runs_done(), c.runs_total(),
              c.message().empty() ? "" : ": ", c.message());
  dds_->PublishEvent(id_, -1, queued ? "campaign_interrupted" : "campaign_finished",
                     "{\"state\": \"" + v1::CampaignState_Name(c.state()) + "\"}");
  if (queued) return;
  v1::CampaignEvent e;
  e.set_runs_done(c.runs_done());
  e.set_runs_total(c.runs_total());
  *e.mutable_campaign_finished() = c;
  watchers_->Broadcast(id_, e);
}

}  // namespace conelab::server
