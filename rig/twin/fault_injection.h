// A Platform wrapper that injects faults into a real (or simulated) platform on chosen cycles,
// after LevelDB's EnvWrapper: it proves the runner's watchdog paths in tests without touching
// the platform it wraps. Faults, each from a rig time on:
//   leg offset   a measured leg reads `offset_m` off (a slipping encoder: tracking error)
//   read failure ReadLegs returns UNAVAILABLE
//   frozen       ReadLegs keeps returning the last value and time stamp (measurements stopped)
//   corrupt      the measured legs are replaced by lengths no pose satisfies (FK fails)
// Not thread-safe, like the platform it wraps.
#pragma once

#include <limits>

#include "rig/interfaces.h"

namespace conelab::rig {

class FaultInjectingPlatform final : public Platform {
 public:
  explicit FaultInjectingPlatform(Platform* inner) : inner_(inner) {}

  void InjectLegOffset(int leg, double offset_m, double from_t_s) {
    offset_leg_ = leg;
    offset_m_ = offset_m;
    offset_from_ = from_t_s;
  }
  void FailReadsFrom(double t_s) { fail_from_ = t_s; }
  void FreezeFrom(double t_s) { freeze_from_ = t_s; }
  void CorruptFrom(double t_s) { corrupt_from_ = t_s; }

  const StewartGeometry& geometry() const override { return inner_->geometry(); }
  double servo_period_s() const override { return inner_->servo_period_s(); }
  double encoder_resolution_m() const override { return inner_->encoder_resolution_m(); }
  Status Command(const LegVector& legs_m, const LegVector& rates_m_s) override {
    CONELAB_RETURN_IF_ERROR(RequireActive("platform command"));
    return inner_->Command(legs_m, rates_m_s);
  }
  Status ReadLegs(LegVector* legs_m, double* t_s) override {
    CONELAB_RETURN_IF_ERROR(RequireActive("platform read"));
    LegVector legs;
    double t = 0.0;
    CONELAB_RETURN_IF_ERROR(inner_->ReadLegs(&legs, &t));
    if (t >= fail_from_) return Status(StatusCode::kUnavailable, "injected: encoder bus down");
    if (t >= freeze_from_) {
      if (!frozen_) {
        frozen_ = true;
        frozen_legs_ = legs;
        frozen_t_ = t;
      }
      *legs_m = frozen_legs_;
      *t_s = frozen_t_;
      return Status::Ok();
    }
    if (t >= offset_from_ && offset_leg_ >= 0) legs[offset_leg_] += offset_m_;
    if (t >= corrupt_from_) legs = LegVector::Constant(legs.minCoeff() * 0.05);
    *legs_m = legs;
    *t_s = t;
    return Status::Ok();
  }
  uint32_t faults() const override { return inner_->faults(); }

 protected:
  Status OnConfigure() override { return Forward(&Lifecycle::Configure, LifecycleState::kInactive); }
  Status OnActivate() override { return Forward(&Lifecycle::Activate, LifecycleState::kActive); }
  Status OnDeactivate() override { return Forward(&Lifecycle::Deactivate, LifecycleState::kInactive); }

 private:
  Status Forward(Status (Lifecycle::*transition)(), LifecycleState target) {
    if (inner_->state() == target) return Status::Ok();
    return (inner_->*transition)();
  }

  static constexpr double kNever = std::numeric_limits<double>::infinity();
  Platform* inner_;
  int offset_leg_ = -1;
  double offset_m_ = 0.0, offset_from_ = kNever;
  double fail_from_ = kNever, freeze_from_ = kNever, corrupt_from_ = kNever;
  bool frozen_ = false;
  LegVector frozen_legs_ = LegVector::Zero();
  double frozen_t_ = 0.0;
};

}  // namespace conelab::rig
