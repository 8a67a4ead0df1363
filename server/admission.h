// Admission of submitted campaigns: the request resolved (preset, overrides, submitter) and its
// rights checked, a retried request id answered with its campaign, the whole plan checked against
// the rig in bounded slots, the submitter's limit, and the durable insert — atomic from the
// request-id check to the insert. Thread-safe.
#pragma once

#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "conelab/v1/rig_service.pb.h"
#include "core/common/status.h"
#include "rig/rig.h"
#include "server/scheduler_options.h"
#include "storage/campaign_store.h"

namespace conelab::server {

class Admission {
 public:
  // All three outlive the admission.
  Admission(const SchedulerOptions* options, rig::Rig* rig, storage::CampaignStore* store)
      : options_(options), rig_(rig), store_(store) {}

  // Queues the campaign `request` asks for; `created` is false when it is a retry of a request
  // id `who` used before for the same campaign. INVALID_ARGUMENT / OUT_OF_RANGE name the field
  // (nothing is stored); ALREADY_EXISTS for a request id used for another campaign;
  // PERMISSION_DENIED for a priority above kMaxOperatorPriority from a non-admin;
  // RESOURCE_EXHAUSTED at the submitter's limit or past options.plan_budget_s of planning;
  // CANCELLED when `client_gone` turns true during planning.
  StatusOr<v1::SubmitCampaignResponse> Admit(const v1::SubmitCampaignRequest& request,
                                             const Submitter& who,
                                             const std::function<bool()>& client_gone);

 private:
  // The resolved spec of a request (preset, overrides, submitter), before planning.
  StatusOr<v1::CampaignSpec> Resolve(const v1::SubmitCampaignRequest& request,
                                     const Submitter& who) const;
  // The campaign `who` created with `request_id`: its response when the spec is the same,
  // ALREADY_EXISTS when not, nullopt when the id is new.
  StatusOr<std::optional<v1::SubmitCampaignResponse>> Existing(const std::string& request_id,
                                                               const Submitter& who,
                                                               const v1::CampaignSpec& spec);
  // The plan: its cheap checks at once, then the costly ones in a slot (one per submitter and at
  // most one per core, so that one submitter's huge campaign holds one slot and nobody else's
  // submission waits behind it while another slot is free).
  StatusOr<rig::Campaign> Plan(const v1::CampaignSpec& spec, const Submitter& who,
                               const std::function<bool()>& client_gone);

  const SchedulerOptions* options_;
  rig::Rig* rig_;
  storage::CampaignStore* store_;
  std::mutex admission_mutex_;  // one submission at a time from the request-id check to insert
  // planning_ (the submitters planning) under plan_mutex_ (a condition variable, not a
  // timed_mutex: ThreadSanitizer does not see std::timed_mutex's timed lock on this toolchain).
  std::mutex plan_mutex_;
  std::condition_variable plan_cv_;
  std::set<std::string> planning_;
};

// A globally unique campaign id: "cmp-" + 32 hex digits of randomness.
std::string NewCampaignId();

}  // namespace conelab::server
