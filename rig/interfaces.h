// The rig's hardware interfaces. A real hexapod controller, a real turntable and a real
// inclinometer driver implement exactly these; the digital twin (rig/twin/simulated_rig.h) is one more
// implementation. Nothing above rig/ knows which it talks to.
//
// Time: every timestamp is seconds on the rig's one clock, zero at the start of a test point.
// Thread safety: a component is driven by one thread (the test-point runner).
#pragma once

#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "core/kinematics/stewart_geometry.h"
#include "core/sensor/inclinometer_model.h"
#include "rig/lifecycle.h"

namespace conelab::rig {

// A 6-DOF Stewart platform driven leg by leg, one servo cycle at a time.
class Platform : public Lifecycle {
 public:
  virtual const StewartGeometry& geometry() const = 0;
  virtual double servo_period_s() const = 0;
  // Sends one servo cycle's leg-length setpoints [m] with their rates [m/s] (for feedforward);
  // returns once the cycle has elapsed. FAILED_PRECONDITION unless active.
  virtual Status Command(const LegVector& legs_m, const LegVector& leg_rates_m_s) = 0;
  // The encoder leg lengths [m] at the end of the last cycle and their time [s].
  virtual Status ReadLegs(LegVector* legs_m, double* t_s) = 0;
  // One count of the leg encoders [m] (the reference pose's uncertainty budget).
  virtual double encoder_resolution_m() const = 0;
  // Latched fault bits (0: none).
  virtual uint32_t faults() const = 0;
};

// A two-axis precision turntable. Axis 0 is the outer axis (pitch: about the world y axis),
// axis 1 the inner axis (roll: about the outer-rotated x axis), so the table's orientation is
// R = Ry(angle_0) Rx(angle_1) and its ZYX roll and pitch are exactly the inner and outer angles.
class Turntable : public Lifecycle {
 public:
  virtual double servo_period_s() const = 0;
  virtual Status Command(const Eigen::Vector2d& angles_rad, const Eigen::Vector2d& rates_rad_s) = 0;
  virtual Status ReadAngles(Eigen::Vector2d* angles_rad, double* t_s) = 0;
  // One count of the axes' encoders [rad].
  virtual double encoder_resolution_rad() const = 0;
  virtual uint32_t faults() const = 0;
};

// The device under test.
class Inclinometer : public Lifecycle {
 public:
  virtual std::string_view device() const = 0;
  // Appends the readings received since the last call (receive time on the rig's clock).
  virtual Status Read(std::vector<TiltReading>* out) = 0;
  // The standard uncertainty [s] of a reading's time stamp against the clock that stamps the
  // platform's measurements (the phase's time-skew budget term).
  virtual double stamp_u_s() const = 0;
  // Raw sensor samples, for devices that expose them: asks for them from now on (UNIMPLEMENTED
  // for a device without raw output), then appends those since the last call.
  virtual Status EnableRaw() { return Status(StatusCode::kUnimplemented, "no raw IMU output"); }
  virtual Status ReadRaw(std::vector<ImuSample>* out) {
    (void)out;
    return Status(StatusCode::kUnimplemented, "no raw IMU output");
  }
};

}  // namespace conelab::rig
