// Test hooks of conelab-rigd (not for production), as rig decorators: the scheduler drives the
// wrapped rig like any other and does not know the hook is there.
#pragma once

#include <optional>
#include <string>

#include "rig/rig.h"

namespace conelab::server {

// Every Stewart run fails `at_s` into its motion: an abort (a fatal error: the process dies) or
// an exception out of RunPoint (the executor catches it: the campaign fails, the rig holds).
struct InjectedCrash {
  enum class Kind { kAbort, kThrow };
  Kind kind = Kind::kAbort;
  double at_s = 0.0;
};
// "abort@T" | "throw@T"; nullopt when malformed.
std::optional<InjectedCrash> ParseInjectedCrash(const std::string& text);

class CrashingRig final : public rig::Rig {
 public:
  CrashingRig(rig::Rig* inner, InjectedCrash crash) : inner_(inner), crash_(crash) {}
  const rig::RigCapabilities& Capabilities() const override { return inner_->Capabilities(); }
  StatusOr<rig::PointResult> RunPoint(const rig::PlannedPoint& point,
                                      const rig::PointObserver& observer,
                                      const rig::StopToken& stop) override;

 private:
  rig::Rig* inner_;
  InjectedCrash crash_;
};

}  // namespace conelab::server
