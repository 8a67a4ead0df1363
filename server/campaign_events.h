// A campaign's events, told once and fanned out to everyone who listens: the gRPC watchers of
// WatchCampaign (each with its bounded EventQueue) and the DDS events topic. The executor tells a
// CampaignEvents bound to the campaign what happened (a run started, a run finished, a fault,
// the end); the campaign id is not passed around for every event.
//
// Thread-safe.
#pragma once

#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "conelab/v1/rig_service.pb.h"
#include "server/dds_publisher.h"

namespace conelab::server {

// A watcher's mailbox of events for one campaign, bounded: a watcher that falls `capacity`
// events behind is cut off (overflowed) rather than let the server's memory grow.
class EventQueue {
 public:
  explicit EventQueue(size_t capacity = 1000) : capacity_(capacity) {}
  void Push(const v1::CampaignEvent& event);
  // Waits up to `timeout_ms` for an event; false on timeout.
  bool Pop(v1::CampaignEvent* event, int timeout_ms);
  void Close();
  bool closed() const;
  bool overflowed() const;

 private:
  const size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<v1::CampaignEvent> events_;
  bool closed_ = false;
  bool overflowed_ = false;
};

// The watchers of every campaign.
class Watchers {
 public:
  explicit Watchers(std::string rig_id) : rig_id_(std::move(rig_id)) {}
  void Add(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue);
  void Remove(const std::string& campaign_id, const std::shared_ptr<EventQueue>& queue);
  // Stamps the event (campaign, rig, time) and pushes it to the campaign's watchers; an end
  // (campaign_finished) closes their queues.
  void Broadcast(const std::string& campaign_id, const v1::CampaignEvent& event);

 private:
  const std::string rig_id_;
  std::mutex mutex_;
  std::multimap<std::string, std::weak_ptr<EventQueue>> queues_;
};

// One campaign's events, to its watchers and to DDS.
class CampaignEvents {
 public:
  CampaignEvents(std::string campaign_id, Watchers* watchers, DdsPublisher* dds)
      : id_(std::move(campaign_id)), watchers_(watchers), dds_(dds) {}
  const std::string& campaign_id() const { return id_; }

  // Admitted to the queue (DDS only: nobody watches a campaign before it exists).
  void Queued();
  void Started();
  void RunStarted(int point_index, int replicate, int runs_done, int runs_total);
  void RunFinished(int point_index, int replicate, int runs_done, int runs_total,
                   const std::vector<v1::AxisResult>& axes);
  // The watchdog stopped the platform (a latched fault); the store refused a run.
  void Fault(int point_index);
  void StorageError(int point_index);
  // The campaign ended in `c`'s state, or went back to the queue (QUEUED: DDS only).
  void Ended(const v1::Campaign& c);

 private:
  const std::string id_;
  Watchers* watchers_;
  DdsPublisher* dds_;
};

}  // namespace conelab::server
