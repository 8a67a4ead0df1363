// Running a test point on the digital twin: builds a fresh twin for the point (Stewart platform
// for cones, the two-axis turntable for swings), mounts the device (at the cone's apex plus an
// offset, with the attitude cone's deflection), runs, and returns the analysis. A fresh twin per
// point makes every point independent, deterministic for its seed, and runnable in parallel.
#pragma once

#include <cstdint>

#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_geometry.h"
#include "core/sensor/inclinometer_model.h"
#include "rig/test_point.h"

namespace conelab::rig {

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
};

// OK when the motion's amplitude is within the platform's capability envelope at its frequency;
// otherwise OUT_OF_RANGE naming the amplitude, the largest feasible one and the binding limit.
// Turntable swings are checked against the turntable axis's speed and torque instead.
Status CheckEnvelope(const StewartGeometry& geometry, const MotionSpec& motion,
                     const Eigen::Vector3d& pivot_P);

StatusOr<PointResult> RunSimulatedPoint(const SimulatedPoint& spec,
                                        const PointObserver* observer = nullptr);

}  // namespace conelab::rig
