#include "rig/rig.h"

namespace conelab::rig {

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
