// A simulated MEMS inclinometer: the device under test, selected by a profile name.
//
//   ideal            the true roll/pitch of the sensor frame, every physics step, no lag
//   ideal:cross=C    the same with a cross-axis sensitivity C (|C| <= 0.1): each axis reads
//                    C times the other's tilt too (a reference device with a known defect)
//   lowpass:fc=HZ    the true roll/pitch through an exact first-order low-pass at fc
//   lowpass2:fn=HZ,zeta=Z
//                    the true roll/pitch through a second-order low-pass (natural frequency fn,
//                    damping zeta; bilinear, fn pre-warped): a reference device of known order 2
//   bw-vg500         a realistic dynamic inclinometer of the Bewis BW-VG family: MEMS accelerometer
//                    and gyroscope with their error models (core/sensor/imu_model.h) and the
//                    device's internal 6-state Kalman filter (core/fusion/tilt_filter.h), output
//                    at 100 Hz with its latency. docs/device.md explains how its parameters produce
//                    the paper's behaviour.
//   bw-vg500:filter=complementary | bw-vg500:filter=mahony
//                    the same sensors with an alternative fusion algorithm
//
// The model is stepped at the physics rate with the truth of the sensor frame; readings become
// available after the device's latency and carry their receive time (as a host would stamp them).
// Deterministic for a seed. Not thread-safe.
#pragma once

#include <deque>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/common/status.h"
#include "core/fusion/tilt_filter.h"
#include "core/math/filters.h"
#include "core/sensor/imu_model.h"

namespace conelab {

enum class DeviceKind { kIdeal, kLowPass, kLowPass2, kMems };
enum class FusionKind { kKalman, kComplementary, kMahony };

struct DeviceProfile {
  std::string name;                  // as selected, e.g. "lowpass:fc=2"
  DeviceKind kind = DeviceKind::kIdeal;
  double lowpass_corner_hz = 0.0;    // kLowPass
  double lowpass2_natural_hz = 0.0;  // kLowPass2
  double lowpass2_damping = 0.0;
  double cross_coupling = 0.0;       // kIdeal: roll += C pitch, pitch += C roll
  ImuParams imu;                     // kMems
  FusionKind fusion = FusionKind::kKalman;
  KalmanTiltParams kalman;
  ComplementaryTiltParams complementary;
  MahonyTiltParams mahony;
  double output_rate_hz = 0.0;       // 0: every physics step
  double latency_s = 0.0;
};

// "ideal[:cross=C]", "lowpass:fc=HZ", "lowpass2:fn=HZ,zeta=Z", "bw-vg500[:filter=kalman|complementary|mahony]". INVALID_ARGUMENT
// naming the profile and what is allowed otherwise.
StatusOr<DeviceProfile> ParseDeviceProfile(std::string_view name);
// The names a user can pass (with placeholders for parameters).
std::vector<std::string> DeviceProfileNames();

// The truth of the sensor frame at one instant: orientation, specific force and rate in S.
struct SensorTruth {
  double t_s = 0.0;
  Eigen::Quaterniond q_WS = Eigen::Quaterniond::Identity();
  Eigen::Vector3d specific_force_S = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_S = Eigen::Vector3d::Zero();
};

struct TiltReading {
  double t_s = 0.0;       // receive time on the rig's clock
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
};

class InclinometerModel {
 public:
  InclinometerModel(const DeviceProfile& profile, double physics_rate_hz, uint64_t seed);

  // One physics step with the truth at truth.t_s.
  void Step(const SensorTruth& truth);
  // Moves the readings received by now_s to `out` (appends).
  void Drain(double now_s, std::vector<TiltReading>* out);
  // Keeps the raw accelerometer/gyro samples (MEMS profiles) for DrainRaw; off by default.
  void set_keep_raw(bool keep) { keep_raw_ = keep; }
  // Moves the raw samples kept so far to `out` (appends); none for ideal and lowpass profiles.
  void DrainRaw(std::vector<ImuSample>* out);

  const DeviceProfile& profile() const { return profile_; }

 private:
  void Emit(double measured_at_s, double roll_rad, double pitch_rad);

  DeviceProfile profile_;
  double physics_period_s_;
  std::unique_ptr<ImuModel> imu_;
  std::unique_ptr<TiltFilter> filter_;
  FirstOrderLowPass<2> lowpass_;
  Biquad<2> lowpass2_;
  double last_imu_t_s_ = 0.0;
  bool have_imu_sample_ = false;
  int output_decimation_ = 1;
  int output_counter_ = 0;
  int imu_per_output_ = 1;
  int imu_counter_ = 0;
  std::deque<TiltReading> pending_;
  bool keep_raw_ = false;
  std::vector<ImuSample> raw_;
};

// The device's correction time constant at rest [s], the figure a drift protocol's settling rests
// on: for a fusion filter, the 1/e time of a 1 degree tilt its gyros do not see (its
// accelerometers shown level at once after 120 s at the tilt; seed 1, so a pure function of the
// profile, about 50 ms to compute); a first-order low-pass's 1 / (2 pi fc); a second-order one's
// envelope 1 / (zeta 2 pi fn); 0 for the ideal device.
double FilterTimeConstant(const DeviceProfile& profile, double physics_rate_hz = 1000.0);

// The virtual test behind it, for any device: the 1/e time [s] of the step (to 1 ms; 300 s when
// slower) and the settled roll before and after it [rad].
struct TimeConstantTest {
  double tau_s = 0.0;
  double before_rad = 0.0, after_rad = 0.0;
};
TimeConstantTest RunTimeConstantTest(const DeviceProfile& profile, double physics_rate_hz,
                                     uint64_t seed);

// Roll and pitch of a sensor orientation [rad].
TiltEstimate TiltOf(const Eigen::Quaterniond& q_WS);

}  // namespace conelab
