#include "server/test_hooks.h"

#include <cstdlib>
#include <stdexcept>

#include "core/common/format.h"

namespace conelab::server {

std::optional<InjectedCrash> ParseInjectedCrash(const std::string& text) {
  const size_t at = text.find('@');
  if (at == std::string::npos) return std::nullopt;
  InjectedCrash crash;
  const std::string kind = text.substr(0, at);
  if (kind == "abort") {
    crash.kind = InjectedCrash::Kind::kAbort;
  } else if (kind == "throw") {
    crash.kind = InjectedCrash::Kind::kThrow;
  } else {
    return std::nullopt;
  }
  char* end = nullptr;
  crash.at_s = std::strtod(text.c_str() + at + 1, &end);
  if (end == text.c_str() + at + 1 || *end != '\0' || !(crash.at_s >= 0.0) || crash.at_s > 1e6) {
    return std::nullopt;
  }
  return crash;
}

StatusOr<rig::PointResult> CrashingRig::RunPoint(const rig::PlannedPoint& point,
                                                 const rig::PointObserver& observer,
                                                 const rig::StopToken& stop) {
  if (std::holds_alternative<TurntableSwing>(point.point.motion)) {
    return inner_->RunPoint(point, observer, stop);
  }
  rig::PointObserver crashing = observer;
  const InjectedCrash crash = crash_;
  crashing.on_cycle = [crash, inner = observer.on_cycle](const rig::CycleSample& s) {
    if (inner) inner(s);
    if (s.t_s < crash.at_s) return;
    if (crash.kind == InjectedCrash::Kind::kAbort) std::abort();
    throw std::runtime_error("injected exception at t = " + FormatNumber(s.t_s) + " s");
  };
  return inner_->RunPoint(point, crashing, stop);
}

}  // namespace conelab::server
