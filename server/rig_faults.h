// The rig's two latches. A fault (the watchdog stopped the platform, or the server failed inside
// a campaign) is durable: it survives restarts until an operator resets it. A storage failure
// holds the queue while the store refuses writes; the state of a campaign that ended meanwhile
// stays pending here and is retried until the store takes it. While either is latched no campaign
// starts. Thread-safe.
#pragma once

#include <mutex>
#include <optional>
#include <string>

#include "conelab/v1/rig_service.pb.h"
#include "core/common/status.h"
#include "storage/campaign_store.h"

namespace conelab::server {

class RigFaults {
 public:
  explicit RigFaults(storage::CampaignStore* store) : store_(store) {}

  // Reads the latched fault a previous run left in the store.
  Status Load();

  // The latched fault ("" when none); latching it is durable (a store that refuses the write
  // latches a storage failure too).
  std::string fault() const;
  void Latch(const std::string& message);

  // The latched storage failure ("" when none).
  std::string storage_error() const;
  void LatchStorage(const Status& error);

  // Stores `c`, or keeps it pending and latches the storage failure.
  void Persist(const v1::Campaign& c);
  // Retries storing the pending state; true when nothing is pending any more.
  bool RetryPending();
  // The state of `campaign_id` if it is newer than the store's (not yet persisted).
  std::optional<v1::Campaign> Unpersisted(const std::string& campaign_id) const;

  // Clears the fault; the storage failure too once the pending state is stored and the store
  // takes a write again.
  void Reset();

 private:
  storage::CampaignStore* store_;
  mutable std::mutex mutex_;
  std::string fault_;
  std::string storage_error_;
  std::optional<v1::Campaign> pending_;
};

}  // namespace conelab::server
