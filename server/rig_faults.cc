#include "server/rig_faults.h"

#include <spdlog/spdlog.h>

namespace conelab::server {
namespace {

constexpr const char* kLatchedFaultKey = "latched_fault";

}  // namespace

Status RigFaults::Load() {
  StatusOr<std::string> latched = store_->GetMeta(kLatchedFaultKey);
  if (!latched.ok()) return latched.status();
  std::lock_guard<std::mutex> lock(mutex_);
  fault_ = *latched;
  return Status::Ok();
}

std::string RigFaults::fault() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return fault_;
}

void RigFaults::Latch(const std::string& message) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_ = message;
  }
  spdlog::error("fault latched: {}", message);
  if (const Status s = store_->SetMeta(kLatchedFaultKey, message); !s.ok()) LatchStorage(s);
}

std::string RigFaults::storage_error() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return storage_error_;
}

void RigFaults::LatchStorage(const Status& error) {
  spdlog::error("storage fault latched: {}", error.message());
  std::lock_guard<std::mutex> lock(mutex_);
  storage_error_ = "storage: " + error.message();
}

void RigFaults::Persist(const v1::Campaign& c) {
  const Status s = store_->UpdateCampaign(c);
  std::lock_guard<std::mutex> lock(mutex_);
  if (s.ok()) {
    if (pending_ && pending_->campaign_id() == c.campaign_id()) pending_.reset();
    return;
  }
  storage_error_ = "storage: " + s.message();
  pending_ = c;
}

bool RigFaults::RetryPending() {
  std::optional<v1::Campaign> pending;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    pending = pending_;
  }
  if (pending && store_->UpdateCampaign(*pending).ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (pending_ && pending_->campaign_id() == pending->campaign_id()) pending_.reset();
  }
  std::lock_guard<std::mutex> lock(mutex_);
  return !pending_.has_value();
}

std::optional<v1::Campaign> RigFaults::Unpersisted(const std::string& campaign_id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (pending_ && pending_->campaign_id() == campaign_id) return pending_;
  return std::nullopt;
}

void RigFaults::Reset() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fault_.clear();
  }
  if (const Status s = store_->SetMeta(kLatchedFaultKey, ""); !s.ok()) LatchStorage(s);
  if (!storage_error().empty() && RetryPending() && store_->Ping().ok()) {
    std::lock_guard<std::mutex> lock(mutex_);
    storage_error_.clear();
  }
}

}  // namespace conelab::server
