// The rig the campaign fuzzers plan for: the default platform with short bounds. Planning generates
// every servo cycle's command of every point (the submission check), so a point's cost is its
// duration: the slowest allowed servo rate and 5 s points keep one input to a millisecond or so,
// and the fuzzer explores the validation's branches instead of repeating one long plan.
#pragma once

#include "rig/campaign.h"

namespace conelab {

// Each point also costs an envelope search (up to 4096 samples of a dual cone, some 40 times):
// inputs of a few points explore the validation's branches; more points only repeat them (the
// 2000-point limit has its own test).
inline constexpr int kFuzzMaxPoints = 4;

inline rig::RigBounds FuzzBounds() {
  rig::RigBounds bounds;
  bounds.servo_rate_hz = 100.0;
  bounds.max_point_duration_s = 5.0;
  bounds.max_campaign_motion_s = 20.0;
  // A coarse envelope search (a dual cone's steady state: 512 samples, not 4096): the same
  // code, an eighth of the work.
  bounds.envelope_samples_per_period = 32;
  return bounds;
}

}  // namespace conelab
