#include "rig/rig.h"

#include "core/common/format.h"
#include "core/math/units.h"

namespace conelab::rig {

Status CheckSwing(const RigCapabilities& rig, const TurntableSwing& swing) {
  if (!rig.has_turntable || !rig.turntable_amplitude_limit_rad) {
    return FailedPrecondition("this rig (" + rig.kind + ") has no turntable");
  }
  return CheckSwingAmplitude(swing, rig.turntable_amplitude_limit_rad(swing.frequency_hz));
}

Status CheckSwingAmplitude(const TurntableSwing& swing, double limit) {
  if (swing.amplitude_rad <= limit) return Status::Ok();
  return OutOfRange("swing amplitude " + FormatNumber(RadToDeg(swing.amplitude_rad)) +
                    " deg is beyond the turntable's capability at " +
                    FormatNumber(swing.frequency_hz) + " Hz: at most " +
                    FormatNumberDown(RadToDeg(limit)) + " deg (limit: axis speed and torque)");
}

std::vector<EnvelopeSample> ClassicalEnvelope(const StewartGeometry& geometry) {
  std::vector<EnvelopeSample> out;
  for (const double f : {0.1, 0.2, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 5.0, 6.0, 8.0, 10.0}) {
    const EnvelopeResult e =
        CapabilityEnvelope(geometry, ClassicalCone{0.0, f}, Eigen::Vector3d(0, 0, 0.1));
    out.push_back({f, e.max_amplitude_rad, e.limiting});
  }
  return out;
}

}  // namespace conelab::rig
