// conelab.v1.TestPoint -> the motion it names (core/motion), every field checked with its path
// ("points[3].freq_hz") and range; the motion's label in outputs. Planning a whole campaign is
// domain code: rig/plan.h.
#pragma once

#include <string>

#include "conelab/v1/campaign.pb.h"
#include "core/common/status.h"
#include "core/motion/motion.h"

namespace conelab {

// Errors about the fields under one path prefix ("points[3]."): a range, or a message.
class FieldError {
 public:
  explicit FieldError(std::string path) : path_(std::move(path)) {}
  // OK when `value` is finite and in the range; else INVALID_ARGUMENT "<path><field> must be in
  // [lo, hi] <unit>, got <value>".
  Status Range(const char* field, double value, double lo, bool lo_open, double hi, bool hi_open,
               const char* unit) const;
  Status Message(const std::string& text) const { return InvalidArgument(path_ + text); }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// The point's motion with a zero amplitude (its amplitude is planned: rig/plan.h).
StatusOr<MotionSpec> MotionOf(const v1::TestPoint& p, const FieldError& e);

// The motion label used in outputs: "classical", "attitude", "dual", "turntable".
std::string MotionName(const MotionSpec& motion);

}  // namespace conelab
