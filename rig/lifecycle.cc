#include "rig/lifecycle.h"

#include <string>

namespace conelab::rig {

std::string_view LifecycleStateName(LifecycleState state) {
  switch (state) {
    case LifecycleState::kUnconfigured: return "unconfigured";
    case LifecycleState::kInactive: return "inactive";
    case LifecycleState::kActive: return "active";
    case LifecycleState::kFault: return "fault";
  }
  return "unknown";
}

Status Lifecycle::Configure() {
  if (state_ != LifecycleState::kUnconfigured && state_ != LifecycleState::kInactive) {
    return FailedPrecondition("configure: component is " +
                              std::string(LifecycleStateName(state_)));
  }
  CONELAB_RETURN_IF_ERROR(OnConfigure());
  state_ = LifecycleState::kInactive;
  return Status::Ok();
}

Status Lifecycle::Activate() {
  if (state_ != LifecycleState::kInactive) {
    return FailedPrecondition("activate: component is " + std::string(LifecycleStateName(state_)));
  }
  CONELAB_RETURN_IF_ERROR(OnActivate());
  state_ = LifecycleState::kActive;
  return Status::Ok();
}

Status Lifecycle::Deactivate() {
  if (state_ != LifecycleState::kActive) {
    return FailedPrecondition("deactivate: component is " +
                              std::string(LifecycleStateName(state_)));
  }
  CONELAB_RETURN_IF_ERROR(OnDeactivate());
  state_ = LifecycleState::kInactive;
  return Status::Ok();
}

Status Lifecycle::BringUp() {
  if (state_ == LifecycleState::kUnconfigured) CONELAB_RETURN_IF_ERROR(Configure());
  if (state_ == LifecycleState::kInactive) CONELAB_RETURN_IF_ERROR(Activate());
  return RequireActive("bring-up");
}

Status Lifecycle::RequireActive(std::string_view what) const {
  if (state_ == LifecycleState::kActive) return Status::Ok();
  return FailedPrecondition(std::string(what) + ": component is " +
                            std::string(LifecycleStateName(state_)) + ", not active");
}

}  // namespace conelab::rig
