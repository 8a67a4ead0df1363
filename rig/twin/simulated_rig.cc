#include "rig/twin/simulated_rig.h"

#include <cmath>
#include <string>
#include <vector>

#include "core/common/format.h"
#include "core/kinematics/pose_predictor.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"

namespace conelab::rig {

// ---- Sensor truth ----

SensorTruthTracker::SensorTruthTracker(const Eigen::Vector3d& p_PS_P,
                                       const Eigen::Quaterniond& q_PS, double dt_s,
                                       const Pose& initial_pose, double initial_t_s)
    : p_PS_P_(p_PS_P), q_PS_(q_PS), dt_(dt_s) {
  // Before the start the platform rests at its initial pose.
  for (int i = 0; i < 3; ++i) {
    p_[i] = initial_pose.p_BP_B + initial_pose.q_BP * p_PS_P_;
    q_[i] = initial_pose.q_BP * q_PS_;
    t_[i] = initial_t_s - (2 - i) * dt_s;
  }
}

SensorTruth SensorTruthTracker::Push(double t_s, const Pose& X_BP) {
  p_[0] = p_[1];
  p_[1] = p_[2];
  q_[0] = q_[1];
  q_[1] = q_[2];
  t_[0] = t_[1];
  t_[1] = t_[2];
  p_[2] = X_BP.p_BP_B + X_BP.q_BP * p_PS_P_;
  q_[2] = X_BP.q_BP * q_PS_;
  if (q_[2].dot(q_[1]) < 0.0) q_[2].coeffs() *= -1.0;  // keep the sequence on one hemisphere
  t_[2] = t_s;

  SensorTruth truth;
  truth.t_s = t_[1];
  truth.q_WS = q_[1];
  const Eigen::Vector3d a_W = (p_[2] - 2.0 * p_[1] + p_[0]) / (dt_ * dt_);
  // Body rate: the mean of the two body-frame rotation increments around the middle pose (a
  // rotation vector is the same in the frames before and after its own rotation).
  truth.rate_S = (QuaternionLog(q_[0].conjugate() * q_[1]) + QuaternionLog(q_[1].conjugate() * q_[2])) /
                 (2.0 * dt_);
  // Specific force: f = a - g_W with g_W = -g z_W, expressed in S.
  truth.specific_force_S =
      q_[1].conjugate() * (a_W + Eigen::Vector3d(0.0, 0.0, kStandardGravity_m_s2));
  return truth;
}

namespace {

Status ValidateCommon(double servo_rate_hz, const ActuatorParams& a, const CascadeTuning& t,
                      const DeviceProfile& device) {
  if (!(std::isfinite(servo_rate_hz) && servo_rate_hz >= 100.0 && servo_rate_hz <= 10000.0)) {
    return InvalidArgument("servo_rate_hz must be in [100, 10000] Hz, got " +
                           FormatNumber(servo_rate_hz));
  }
  CONELAB_RETURN_IF_ERROR(ValidateServo(a, t, 1.0 / servo_rate_hz));
  if (device.kind == DeviceKind::kMems) {
    CONELAB_RETURN_IF_ERROR(ValidateImu(device.imu, servo_rate_hz));
  }
  return Status::Ok();
}

// The inclinometer side of a twin: the device model fed by the twin's physics.
class SimInclinometer final : public Inclinometer {
 public:
  SimInclinometer(const DeviceProfile& profile, double physics_rate_hz, uint64_t seed)
      : model_(profile, physics_rate_hz, seed), stamp_u_s_(1.0 / physics_rate_hz / std::sqrt(6.0)) {}
  std::string_view device() const override { return model_.profile().name; }
  // The rig's clock ticks once per servo cycle and stamps a reading and a leg measurement each
  // to a tick, independently: their difference is triangular, u = tick / sqrt(6). (The twin's own
  // stamps are exact; this is the budget of the acquisition it stands for.)
  double stamp_u_s() const override { return stamp_u_s_; }
  Status Read(std::vector<TiltReading>* out) override {
    CONELAB_RETURN_IF_ERROR(RequireActive("inclinometer read"));
    model_.Drain(now_s_, out);
    return Status::Ok();
  }
  Status EnableRaw() override {
    if (model_.profile().kind != DeviceKind::kMems) return Inclinometer::EnableRaw();
    model_.set_keep_raw(true);
    return Status::Ok();
  }
  Status ReadRaw(std::vector<ImuSample>* out) override {
    CONELAB_RETURN_IF_ERROR(RequireActive("inclinometer raw read"));
    model_.DrainRaw(out);
    return Status::Ok();
  }
  InclinometerModel& model() { return model_; }
  void set_now(double t_s) { now_s_ = t_s; }

  // Runs the device at rest (truth constant) from -duration to 0 and discards its readings:
  // a powered, settled device at the start of the test.
  void WarmUp(const SensorTruth& at_rest, double duration_s, double dt_s) {
    const long steps = std::lround(duration_s / dt_s);
    SensorTruth truth = at_rest;
    for (long k = -steps; k < 0; ++k) {
      truth.t_s = static_cast<double>(k) * dt_s;
      model_.Step(truth);
    }
    std::vector<TiltReading> discard;
    model_.Drain(0.0, &discard);
  }

 private:
  InclinometerModel model_;
  double stamp_u_s_;
  double now_s_ = 0.0;
};

}  // namespace

// ---- Stewart platform twin ----

Status ValidateStewartTwin(const StewartTwinConfig& c) {
  CONELAB_RETURN_IF_ERROR(ValidateGeometry(c.geometry));
  CONELAB_RETURN_IF_ERROR(ValidateCommon(c.servo_rate_hz, c.actuator, c.tuning, c.device));
  if (!c.p_PS_P.allFinite()) return InvalidArgument("sensor mounting point must be finite");
  return Status::Ok();
}

class SimulatedStewartRig::Twin {
 public:
  explicit Twin(const StewartTwinConfig& c)
      : config_(c),
        dt_(1.0 / c.servo_rate_hz),
        servo_(c.actuator, c.tuning,
               InverseKinematics(c.geometry, c.geometry.HomePose()).array(),
               Rng::Derive(c.seed, 101)),
        true_pose_(c.geometry.HomePose()),
        tracker_(c.p_PS_P, c.q_PS, dt_, c.geometry.HomePose(), 0.0),
        platform_(this),
        inclinometer_(c.device, c.servo_rate_hz, Rng::Derive(c.seed, 202)) {
    // The true pose at rest: forward kinematics of the servo's resting legs (the encoder and
    // the home pose agree to a count).
    const FkResult fk = ForwardKinematics(c.geometry, servo_.position().matrix(), true_pose_);
    CONELAB_DEMAND(fk.ok());
    true_pose_ = fk.pose;
    predictor_.Reset(true_pose_);
    SensorTruth rest;
    rest.q_WS = true_pose_.q_BP * c.q_PS;
    rest.specific_force_S =
        rest.q_WS.conjugate() * Eigen::Vector3d(0.0, 0.0, kStandardGravity_m_s2);
    inclinometer_.WarmUp(rest, c.device_warmup_s, dt_);
  }

  class SimPlatform final : public Platform {
   public:
    explicit SimPlatform(Twin* twin) : twin_(twin) {}
    const StewartGeometry& geometry() const override { return twin_->config_.geometry; }
    double servo_period_s() const override { return twin_->dt_; }
    double encoder_resolution_m() const override {
      return twin_->config_.actuator.encoder_resolution;
    }
    Status Command(const LegVector& legs_m, const LegVector& rates_m_s) override {
      CONELAB_RETURN_IF_ERROR(RequireActive("platform command"));
      if (!legs_m.allFinite() || !rates_m_s.allFinite()) {
        return InvalidArgument("platform command: leg setpoints must be finite");
      }
      return twin_->Step(legs_m, rates_m_s);
    }
    Status ReadLegs(LegVector* legs_m, double* t_s) override {
      CONELAB_RETURN_IF_ERROR(RequireActive("platform read"));
      *legs_m = twin_->servo_.encoder().matrix();
      *t_s = twin_->t_;
      return Status::Ok();
    }
    uint32_t faults() const override { return twin_->faults_; }

   private:
    Twin* twin_;
  };

  Status Step(const LegVector& legs_m, const LegVector& rates_m_s) {
    servo_.Step(legs_m.array(), rates_m_s.array(), dt_);
    t_ = static_cast<double>(++cycle_) * dt_;
    // The physical pose: from the true leg lengths, warm-started from the last one.
    const FkResult fk =
        ForwardKinematics(config_.geometry, servo_.position().matrix(), predictor_.Predict());
    if (!fk.ok()) {
      faults_ |= 1u;
      return Internal("simulated platform: the physical pose is lost (" +
                      FkFailureStatus(fk).message() + ")");
    }
    true_pose_ = fk.pose;
    predictor_.Push(true_pose_);
    inclinometer_.model().Step(tracker_.Push(t_, true_pose_));
    inclinometer_.set_now(t_);
    return Status::Ok();
  }

  StewartTwinConfig config_;
  double dt_;
  ServoAxes<kLegCount> servo_;
  Pose true_pose_;
  PosePredictor predictor_{Pose{}};
  SensorTruthTracker tracker_;
  SimPlatform platform_;
  SimInclinometer inclinometer_;
  long cycle_ = 0;
  double t_ = 0.0;
  uint32_t faults_ = 0;
};

SimulatedStewartRig::SimulatedStewartRig(const StewartTwinConfig& config)
    : twin_(std::make_unique<Twin>(config)) {}
SimulatedStewartRig::~SimulatedStewartRig() = default;
Platform& SimulatedStewartRig::platform() { return twin_->platform_; }
Inclinometer& SimulatedStewartRig::inclinometer() { return twin_->inclinometer_; }
const Pose& SimulatedStewartRig::true_pose() const { return twin_->true_pose_; }

// ---- Turntable twin ----

Status ValidateTurntableTwin(const TurntableTwinConfig& c) {
  CONELAB_RETURN_IF_ERROR(ValidateCommon(c.servo_rate_hz, c.actuator, c.tuning, c.device));
  if (!c.p_TS_T.allFinite()) return InvalidArgument("sensor offset must be finite");
  return Status::Ok();
}

namespace {
Pose TablePose(const Eigen::Array2d& angles) {
  Pose pose;
  pose.q_BP = Eigen::Quaterniond(Eigen::AngleAxisd(angles[0], Eigen::Vector3d::UnitY())) *
              Eigen::Quaterniond(Eigen::AngleAxisd(angles[1], Eigen::Vector3d::UnitX()));
  return pose;
}
}  // namespace

class SimulatedTurntableRig::Twin {
 public:
  explicit Twin(const TurntableTwinConfig& c)
      : config_(c),
        dt_(1.0 / c.servo_rate_hz),
        servo_(c.actuator, c.tuning, Eigen::Array2d::Zero(), Rng::Derive(c.seed, 101)),
        tracker_(c.p_TS_T, c.q_TS, dt_, Pose{}, 0.0),
        table_(this),
        inclinometer_(c.device, c.servo_rate_hz, Rng::Derive(c.seed, 202)) {
    SensorTruth rest;
    rest.q_WS = c.q_TS;
    rest.specific_force_S = c.q_TS.conjugate() * Eigen::Vector3d(0.0, 0.0, kStandardGravity_m_s2);
    inclinometer_.WarmUp(rest, c.device_warmup_s, dt_);
  }

  class SimTable final : public Turntable {
   public:
    explicit SimTable(Twin* twin) : twin_(twin) {}
    double servo_period_s() const override { return twin_->dt_; }
    double encoder_resolution_rad() const override {
      return twin_->config_.actuator.encoder_resolution;
    }
    Status Command(const Eigen::Vector2d& angles_rad, const Eigen::Vector2d& rates) override {
      CONELAB_RETURN_IF_ERROR(RequireActive("turntable command"));
      if (!angles_rad.allFinite() || !rates.allFinite()) {
        return InvalidArgument("turntable command: setpoints must be finite");
      }
      twin_->Step(angles_rad, rates);
      return Status::Ok();
    }
    Status ReadAngles(Eigen::Vector2d* angles_rad, double* t_s) override {
      CONELAB_RETURN_IF_ERROR(RequireActive("turntable read"));
      *angles_rad = twin_->servo_.encoder().matrix();
      *t_s = twin_->t_;
      return Status::Ok();
    }
    uint32_t faults() const override { return 0; }

   private:
    Twin* twin_;
  };

  void Step(const Eigen::Vector2d& angles, const Eigen::Vector2d& rates) {
    servo_.Step(angles.array(), rates.array(), dt_);
    t_ = static_cast<double>(++cycle_) * dt_;
    inclinometer_.model().Step(tracker_.Push(t_, TablePose(servo_.position())));
    inclinometer_.set_now(t_);
  }

  TurntableTwinConfig config_;
  double dt_;
  ServoAxes<2> servo_;
  SensorTruthTracker tracker_;
  SimTable table_;
  SimInclinometer inclinometer_;
  long cycle_ = 0;
  double t_ = 0.0;
};

SimulatedTurntableRig::SimulatedTurntableRig(const TurntableTwinConfig& config)
    : twin_(std::make_unique<Twin>(config)) {}
SimulatedTurntableRig::~SimulatedTurntableRig() = default;
Turntable& SimulatedTurntableRig::turntable() { return twin_->table_; }
Inclinometer& SimulatedTurntableRig::inclinometer() { return twin_->inclinometer_; }

}  // namespace conelab::rig
