// The lifecycle every rig component shares (after ros2_control's hardware interfaces):
//   unconfigured --Configure--> inactive --Activate--> active --Deactivate--> inactive
// with a latched fault state. Subclasses implement the On* hooks; the state machine is here.
#pragma once

#include <string_view>

#include "core/common/status.h"

namespace conelab::rig {

enum class LifecycleState { kUnconfigured, kInactive, kActive, kFault };
std::string_view LifecycleStateName(LifecycleState state);

class Lifecycle {
 public:
  virtual ~Lifecycle() = default;

  Status Configure();
  Status Activate();
  Status Deactivate();
  // Configures and activates as needed; FAILED_PRECONDITION from a fault.
  Status BringUp();
  LifecycleState state() const { return state_; }
  bool active() const { return state_ == LifecycleState::kActive; }

 protected:
  virtual Status OnConfigure() { return Status::Ok(); }
  virtual Status OnActivate() { return Status::Ok(); }
  virtual Status OnDeactivate() { return Status::Ok(); }
  // FAILED_PRECONDITION unless active.
  Status RequireActive(std::string_view what) const;
  void EnterFault() { state_ = LifecycleState::kFault; }

 private:
  LifecycleState state_ = LifecycleState::kUnconfigured;
};

}  // namespace conelab::rig
