#include "server/admission.h"

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include <google/protobuf/util/message_differencer.h>

#include "core/common/format.h"
#include "rig/plan.h"

namespace conelab::server {
namespace {

double NowUnix() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

}  // namespace

std::string NewCampaignId() {
  static std::mutex mutex;
  static std::mt19937_64 rng([] {
    std::random_device device;
    return (static_cast<uint64_t>(device()) << 32) ^ device() ^
           static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count());
  }());
  std::lock_guard<std::mutex> lock(mutex);
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "cmp-%016llx%016llx",
                static_cast<unsigned long long>(rng()), static_cast<unsigned long long>(rng()));
  return buffer;
}

StatusOr<v1::CampaignSpec> Admission::Resolve(const v1::SubmitCampaignRequest& request,
                                              const Submitter& who) const {
  StatusOr<v1::CampaignSpec> resolved = ResolveSubmission(request);
  if (!resolved.ok()) return resolved.status();
  v1::CampaignSpec& spec = *resolved;
  if (!v1::Pacing_IsValid(spec.pacing())) return InvalidArgument("pacing: unknown value");
  spec.set_submitter(who.name);
  if (!v1::InterruptPolicy_IsValid(spec.on_interrupt())) {
    return InvalidArgument("on_interrupt: unknown value");
  }
  if (spec.priority() < kMinPriority || spec.priority() > kMaxPriority) {
    return InvalidArgument("priority must be in [" + std::to_string(kMinPriority) + ", " +
                           std::to_string(kMaxPriority) + "], got " +
                           std::to_string(spec.priority()));
  }
  if (spec.priority() > kMaxOperatorPriority && !who.admin) {
    return PermissionDenied("priority " + std::to_string(spec.priority()) + " is above " +
                            std::to_string(kMaxOperatorPriority) + ": the top of the range needs "
                            "the admin role");
  }
  return resolved;
}

StatusOr<std::optional<v1::SubmitCampaignResponse>> Admission::Existing(
    const std::string& request_id, const Submitter& who, const v1::CampaignSpec& spec) {
  if (request_id.empty()) return std::optional<v1::SubmitCampaignResponse>();
  StatusOr<std::optional<std::string>> found =
      store_->FindRequest(options_->rig_id, who.name, request_id);
  if (!found.ok()) return found.status();
  if (!*found) return std::optional<v1::SubmitCampaignResponse>();
  StatusOr<v1::Campaign> stored = store_->GetCampaign(**found);
  if (!stored.ok()) return stored.status();
  if (!google::protobuf::util::MessageDifferencer::Equals(stored->spec(), spec)) {
    return AlreadyExists("request_id " + QuoteForMessage(request_id) + " was used for another "
                         "campaign (" + **found + "); a retry must send the same campaign, a new "
                         "campaign needs a new request_id");
  }
  v1::SubmitCampaignResponse r;
  r.set_campaign_id(**found);
  r.set_created(false);
  return std::optional<v1::SubmitCampaignResponse>(r);
}

StatusOr<rig::Campaign> Admission::Plan(const v1::CampaignSpec& spec, const Submitter& who,
                                        const std::function<bool()>& client_gone) {
  // The cheap checks first, outside a slot: a campaign with a bad field is refused at once, even
  // while other plans hold every slot.
  StatusOr<rig::Campaign> plan = CheckCampaign(spec, rig_->Capabilities(), options_->bounds);
  if (!plan.ok()) return plan.status();
  const auto budget_end = std::chrono::steady_clock::now() +
                          std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(options_->plan_budget_s));
  auto gone = [&] { return client_gone && client_gone(); };
  auto over_budget = [&] { return std::chrono::steady_clock::now() > budget_end; };
  const Status too_long = ResourceExhausted(
      "checking the campaign's plan (every leg command of every point) takes more than " +
      FormatNumber(options_->plan_budget_s) + " s; split it into smaller campaigns");
  {
    std::unique_lock<std::mutex> lock(plan_mutex_);
    const size_t slots = std::max(1u, std::thread::hardware_concurrency());
    while (planning_.count(who.name) != 0 || planning_.size() >= slots) {
      if (gone()) return Status(StatusCode::kCancelled, "the client went away");
      if (over_budget()) return too_long;
      plan_cv_.wait_for(lock, std::chrono::milliseconds(20));
    }
    planning_.insert(who.name);
  }
  struct PlanSlot {  // given back however planning ends
    Admission* a;
    const std::string& submitter;
    ~PlanSlot() {
      {
        std::lock_guard<std::mutex> lock(a->plan_mutex_);
        a->planning_.erase(submitter);
      }
      a->plan_cv_.notify_all();
    }
  };
  const Status finished = [&] {
    const PlanSlot slot{this, who.name};
    return FinishPlan(spec, rig_->Capabilities(), options_->bounds,
                      [&] { return gone() || over_budget(); }, &*plan);
  }();
  if (finished.code() == StatusCode::kCancelled) {
    return gone() ? Status(StatusCode::kCancelled, "the client went away") : too_long;
  }
  if (!finished.ok()) return finished;
  return plan;
}

StatusOr<v1::SubmitCampaignResponse> Admission::Admit(const v1::SubmitCampaignRequest& request,
                                                      const Submitter& who,
                                                      const std::function<bool()>& client_gone) {
  StatusOr<v1::CampaignSpec> resolved = Resolve(request, who);
  if (!resolved.ok()) return resolved.status();
  const v1::CampaignSpec& spec = *resolved;
  // A retry returns before the (costly) planning.
  StatusOr<std::optional<v1::SubmitCampaignResponse>> retry =
      Existing(request.request_id(), who, spec);
  if (!retry.ok()) return retry.status();
  if (*retry) return **retry;
  // The whole campaign against this rig before storing anything, while the client waits.
  const StatusOr<rig::Campaign> plan = Plan(spec, who, client_gone);
  if (!plan.ok()) return plan.status();

  v1::Campaign c;
  c.set_campaign_id(NewCampaignId());
  c.set_rig_id(options_->rig_id);
  c.set_device_serial(options_->device_serial);
  c.set_request_id(request.request_id());
  c.set_name(spec.name());
  c.set_state(v1::CAMPAIGN_STATE_QUEUED);
  c.set_submitter(who.name);
  c.set_submitted_unix_s(NowUnix());
  c.set_runs_total(static_cast<int>(plan->points.size()) * plan->replicates);
  c.set_pacing(spec.pacing() == v1::PACING_UNSPECIFIED ? options_->default_pacing : spec.pacing());
  c.set_priority(spec.priority());
  *c.mutable_spec() = spec;
  // Admission is atomic: the request-id check, the count and the insert see one another.
  std::lock_guard<std::mutex> admit(admission_mutex_);
  retry = Existing(request.request_id(), who, spec);
  if (!retry.ok()) return retry.status();
  if (*retry) return **retry;
  if (who.max_active > 0) {
    StatusOr<int> active = store_->CountActive(options_->rig_id, who.name);
    if (!active.ok()) return active.status();
    if (*active >= who.max_active) {
      return ResourceExhausted(QuoteForMessage(who.name) + " already has " +
                               std::to_string(*active) + " campaigns queued or running (limit " +
                               std::to_string(who.max_active) + "); wait for one to end");
    }
  }
  CONELAB_RETURN_IF_ERROR(store_->InsertCampaign(c));
  v1::SubmitCampaignResponse r;
  r.set_campaign_id(c.campaign_id());
  r.set_created(true);
  return r;
}

}  // namespace conelab::server
