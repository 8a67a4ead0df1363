// Running a test point on the digital twin: builds a fresh twin for the point (Stewart platform
// for cones, the two-axis turntable for swings), mounts the device (at the cone's apex plus an
// offset, with the attitude cone's deflection), runs, and returns the analysis. A fresh twin per
// point makes every point independent, deterministic for its seed, and runnable in parallel.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_geometry.h"
#include "core/sensor/inclinometer_model.h"
#include "rig/point_runner.h"

namespace conelab::rig {

// A fault the twin's platform develops during a run (rig/twin/fault_injection.h): a test hook that
// drives the watchdog paths through the whole stack, e.g. `conelab-rigd --inject-platform-fault`.
struct InjectedPlatformFault {
  enum class Kind { kLegOffset, kReadFailure, kFrozen, kCorrupt };
  Kind kind = Kind::kReadFailure;
  double from_t_s = 0.0;  // rig time of the point's run
};
// "KIND@T": KIND = leg-offset (5 cm on leg 1) | read-failure | frozen | corrupt, T seconds.
StatusOr<InjectedPlatformFault> ParsePlatformFault(std::string_view text);

struct SimulatedPoint {
  TestPointSpec point;
  DeviceProfile device;
  uint64_t seed = 1;
  StewartGeometry geometry = DefaultGeometry();
  Eigen::Vector3d sensor_offset_P = Eigen::Vector3d::Zero();  // from the pivot, in P
  double servo_rate_hz = 1000.0;
  // Check the amplitude against the capability envelope before running (a campaign that has
  // validated its points already turns this off).
  bool check_envelope = true;
  std::optional<InjectedPlatformFault> platform_fault;  // Stewart points only
};

// The twin's turntable: its largest swing amplitude [rad] at a frequency (axis speed and torque).
double TurntableAmplitudeLimit(double frequency_hz);

// OK when the motion's amplitude is within the platform's capability envelope at its frequency;
// otherwise OUT_OF_RANGE naming the amplitude, the largest feasible one and the binding limit.
// Turntable swings are checked against the turntable axis's speed and torque instead.
Status CheckEnvelope(const StewartGeometry& geometry, const MotionSpec& motion,
                     const Eigen::Vector3d& pivot_P);

StatusOr<PointResult> RunSimulatedPoint(const SimulatedPoint& spec,
                                        const PointObserver* observer = nullptr);

}  // namespace conelab::rig
