#include "proto/convert/campaign_convert.h"

#include <cmath>

#include "core/common/format.h"
#include "core/math/units.h"

namespace conelab {

Status FieldError::Range(const char* field, double value, double lo, bool lo_open, double hi,
                         bool hi_open, const char* unit) const {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) &&
                  (hi_open ? value < hi : value <= hi);
  if (ok) return Status::Ok();
  return InvalidArgument(path_ + field + " must be in " + (lo_open ? "(" : "[") +
                         FormatNumber(lo) + ", " + FormatNumber(hi) + (hi_open ? ")" : "]") +
                         (*unit ? " " : "") + unit + ", got " + FormatNumber(value));
}

StatusOr<MotionSpec> MotionOf(const v1::TestPoint& p, const FieldError& e) {
  if (p.reversed() && p.motion() == v1::MOTION_TURNTABLE) {
    return e.Message("reversed applies to cones only (MOTION_CLASSICAL, MOTION_ATTITUDE, MOTION_DUAL)");
  }
  switch (p.motion()) {
    case v1::MOTION_CLASSICAL:
    case v1::MOTION_ATTITUDE: {
      CONELAB_RETURN_IF_ERROR(e.Range("freq_hz", p.freq_hz(), 0, true, kMaxMotionFrequency_hz, false, "Hz"));
      if (p.freq_x_hz() != 0 || p.freq_y_hz() != 0) {
        return e.Message("freq_x_hz / freq_y_hz apply to MOTION_DUAL only");
      }
      if (p.axis() != v1::SWING_AXIS_UNSPECIFIED) return e.Message("axis applies to MOTION_TURNTABLE only");
      const ClassicalCone cone{0.0, p.freq_hz(), p.reversed()};
      if (p.motion() == v1::MOTION_CLASSICAL) {
        if (p.has_deflection()) return e.Message("deflection applies to MOTION_ATTITUDE only");
        return MotionSpec(cone);
      }
      const double k = RadToDeg(kMaxDeflectionAngle_rad);
      const v1::Deflection& d = p.deflection();
      CONELAB_RETURN_IF_ERROR(e.Range("deflection.phi_deg", d.phi_deg(), -k, false, k, false, "deg"));
      CONELAB_RETURN_IF_ERROR(e.Range("deflection.theta_deg", d.theta_deg(), -k, false, k, false, "deg"));
      CONELAB_RETURN_IF_ERROR(e.Range("deflection.psi_deg", d.psi_deg(), -k, false, k, false, "deg"));
      return MotionSpec(AttitudeCone{
          cone, EulerZyx{DegToRad(d.phi_deg()), DegToRad(d.theta_deg()), DegToRad(d.psi_deg())}});
    }
    case v1::MOTION_DUAL:
      CONELAB_RETURN_IF_ERROR(e.Range("freq_x_hz", p.freq_x_hz(), 0, true, kMaxMotionFrequency_hz, false, "Hz"));
      CONELAB_RETURN_IF_ERROR(e.Range("freq_y_hz", p.freq_y_hz(), 0, true, kMaxMotionFrequency_hz, false, "Hz"));
      if (p.freq_hz() != 0) return e.Message("freq_hz does not apply to MOTION_DUAL (use freq_x_hz, freq_y_hz)");
      if (p.has_deflection()) return e.Message("deflection applies to MOTION_ATTITUDE only");
      return MotionSpec(DualFrequencyCone{0.0, p.freq_x_hz(), p.freq_y_hz(), p.reversed()});
    case v1::MOTION_TURNTABLE: {
      CONELAB_RETURN_IF_ERROR(e.Range("freq_hz", p.freq_hz(), 0, true, kMaxMotionFrequency_hz, false, "Hz"));
      if (p.axis() == v1::SWING_AXIS_UNSPECIFIED) {
        return e.Message("axis is required for MOTION_TURNTABLE (SWING_AXIS_ROLL or SWING_AXIS_PITCH)");
      }
      if (p.axis() != v1::SWING_AXIS_ROLL && p.axis() != v1::SWING_AXIS_PITCH) {
        return e.Message("axis must be SWING_AXIS_ROLL or SWING_AXIS_PITCH, got " +
                         std::to_string(p.axis()));
      }
      if (p.has_deflection()) return e.Message("deflection applies to MOTION_ATTITUDE only");
      return MotionSpec(TurntableSwing{
          p.axis() == v1::SWING_AXIS_ROLL ? SwingAxis::kRoll : SwingAxis::kPitch, 0.0, p.freq_hz()});
    }
    default:
      return e.Message(
          "motion must be MOTION_CLASSICAL, MOTION_ATTITUDE, MOTION_DUAL or MOTION_TURNTABLE");
  }
}

std::string MotionName(const MotionSpec& motion) {
  if (std::holds_alternative<ClassicalCone>(motion)) return "classical";
  if (std::holds_alternative<AttitudeCone>(motion)) return "attitude";
  if (std::holds_alternative<DualFrequencyCone>(motion)) return "dual";
  return "turntable";
}

}  // namespace conelab
