// The digital twin of the test rig: a Stewart platform (six servo legs, encoders, the physical
// pose they produce) or a two-axis turntable, carrying a simulated inclinometer.
//
// Each servo cycle the twin steps the servo cascades (core/servo/servo_axis.h) towards the
// commanded setpoints, solves forward kinematics of the *true* leg lengths for the physical pose
// of the top plate, derives the sensor frame's truth from it — orientation, angular rate and
// specific force (acceleration of the mounting point, centripetal and tangential terms included,
// minus gravity) by central differences of the pose sequence — and steps the inclinometer model.
// The encoders report the legs quantized; what the rig calls the "actual" pose is the forward
// kinematics of those measurements, computed above the Platform interface, as on real hardware.
//
// Deterministic: the same configuration and seed give the same numbers, bit for bit.
// Not thread-safe: one twin per test point, driven by one thread.
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/kinematics/stewart_geometry.h"
#include "core/math/pose.h"
#include "core/sensor/inclinometer_model.h"
#include "core/servo/servo_axis.h"
#include "rig/interfaces.h"

namespace conelab::rig {

// Derives the sensor frame's truth from a sequence of platform poses at a fixed step by central
// differences: the truth it returns is for the previous step (one step behind the newest pose).
class SensorTruthTracker {
 public:
  SensorTruthTracker(const Eigen::Vector3d& p_PS_P, const Eigen::Quaterniond& q_PS, double dt_s,
                     const Pose& initial_pose, double initial_t_s);
  SensorTruth Push(double t_s, const Pose& X_BP);

 private:
  Eigen::Vector3d p_PS_P_;
  Eigen::Quaterniond q_PS_;
  double dt_;
  Eigen::Vector3d p_[3];
  Eigen::Quaterniond q_[3];
  double t_[3];
};

struct StewartTwinConfig {
  StewartGeometry geometry = DefaultGeometry();
  ActuatorParams actuator = DefaultLegActuator();
  CascadeTuning tuning = DefaultLegTuning();
  double servo_rate_hz = 1000.0;
  Eigen::Vector3d p_PS_P = Eigen::Vector3d::Zero();          // sensor mounting point, in P
  Eigen::Quaterniond q_PS = Eigen::Quaterniond::Identity();  // mount orientation (deflection)
  DeviceProfile device;
  uint64_t seed = 1;
  double device_warmup_s = 20.0;  // the device runs at rest this long before t = 0
};

struct TurntableTwinConfig {
  ActuatorParams actuator = DefaultTurntableActuator();
  CascadeTuning tuning = DefaultTurntableTuning();
  double servo_rate_hz = 1000.0;
  Eigen::Vector3d p_TS_T = Eigen::Vector3d::Zero();  // sensor offset from the axes' intersection
  Eigen::Quaterniond q_TS = Eigen::Quaterniond::Identity();
  DeviceProfile device;
  uint64_t seed = 1;
  double device_warmup_s = 20.0;
};

// OK when the configuration can run (servo rates consistent, geometry valid, device valid).
Status ValidateStewartTwin(const StewartTwinConfig& config);
Status ValidateTurntableTwin(const TurntableTwinConfig& config);

class SimulatedStewartRig {
 public:
  // Requires ValidateStewartTwin(config).ok().
  explicit SimulatedStewartRig(const StewartTwinConfig& config);
  ~SimulatedStewartRig();
  SimulatedStewartRig(const SimulatedStewartRig&) = delete;
  SimulatedStewartRig& operator=(const SimulatedStewartRig&) = delete;

  Platform& platform();
  Inclinometer& inclinometer();
  // The physical pose of the top plate (forward kinematics of the true leg lengths).
  const Pose& true_pose() const;

 private:
  class Twin;
  std::unique_ptr<Twin> twin_;
};

class SimulatedTurntableRig {
 public:
  explicit SimulatedTurntableRig(const TurntableTwinConfig& config);
  ~SimulatedTurntableRig();
  SimulatedTurntableRig(const SimulatedTurntableRig&) = delete;
  SimulatedTurntableRig& operator=(const SimulatedTurntableRig&) = delete;

  Turntable& turntable();
  Inclinometer& inclinometer();

 private:
  class Twin;
  std::unique_ptr<Twin> twin_;
};

}  // namespace conelab::rig
