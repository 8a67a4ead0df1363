// The capability envelope of a Stewart platform: for a motion at its frequencies (and a pivot),
// the largest amplitude (cone angle, or swing amplitude) whose steady-state execution keeps every
// leg within its stroke, speed and acceleration limits, and which of those limits binds.
//
// The paper sets a 10 deg cone at low frequency and reduces it as the frequency grows "within the
// platform's capability"; the envelope makes that automatic. Stroke depends on the geometry of
// the cone only; leg speed grows ~ A f and acceleration ~ A f^2, so the envelope never grows with
// frequency.
//
// Method: sample the steady-state motion (one period of a single-frequency motion; several
// periods of the slower component of a dual-frequency one), compute exact leg lengths, speeds and
// accelerations (LegMotionOf), scan the amplitude upward in coarse steps to bracket the first
// violation of each limit, then bisect each bracket to `resolution_rad`. The ramp-in and ramp-out
// of a MotionProgram add a small transient on top; a run checks its whole trajectory.
//
// Pure; thread-safe.
#pragma once

#include <string_view>

#include <Eigen/Core>

#include "core/kinematics/stewart_geometry.h"
#include "core/motion/motion.h"

namespace conelab {

enum class EnvelopeLimit {
  kStroke,
  kLegSpeed,
  kLegAcceleration,
  kMotionRange,  // no platform limit binds below the motion model's own maximum amplitude
};
// "stroke", "leg_speed", "leg_acceleration", "motion_range".
std::string_view EnvelopeLimitName(EnvelopeLimit limit);

struct EnvelopeOptions {
  int samples_per_period = 256;
  double scan_step_rad = 0.026179938779914945;  // 1.5 deg
  double resolution_rad = 1e-7;
  // True: each limit's own maximum is searched to `resolution_rad`. False (planning, the rig's
  // reported envelope): only the limits that may bind are, which gives the same max_amplitude_rad
  // and limiting bit for bit in a fraction of the time; a limit that cannot bind reports a lower
  // bound of its maximum (the end of the coarse scan, or the lower end of its bracket).
  bool every_limit = false;
};

struct EnvelopeResult {
  double max_amplitude_rad = 0.0;
  EnvelopeLimit limiting = EnvelopeLimit::kMotionRange;
  // The largest amplitude each limit alone allows (kMaxConeAngle_rad when it never binds); with
  // every_limit false, a lower bound of it for the limits that do not bind.
  double stroke_max_rad = 0.0;
  double leg_speed_max_rad = 0.0;
  double leg_acceleration_max_rad = 0.0;
};

// Requires ValidateGeometry(geometry).ok() and ValidateMotion(spec).ok(); the amplitude in `spec`
// is ignored. p_PC_P is the pivot (cone apex) in the platform frame.
EnvelopeResult CapabilityEnvelope(const StewartGeometry& geometry, const MotionSpec& spec,
                                  const Eigen::Vector3d& p_PC_P,
                                  const EnvelopeOptions& options = {});

// Per-limit verdict for one amplitude, with the worst value seen (used by the envelope and by run
// validation to report which limit a motion breaks and by how much).
struct LimitCheck {
  bool stroke_ok = true;
  bool speed_ok = true;
  bool acceleration_ok = true;
  double min_leg_m = 0.0, max_leg_m = 0.0;
  double max_speed_m_s = 0.0;
  double max_acceleration_m_s2 = 0.0;
};
LimitCheck CheckSteadyStateLimits(const StewartGeometry& geometry, const MotionSpec& spec,
                                  const Eigen::Vector3d& p_PC_P, int samples_per_period = 256);

}  // namespace conelab
