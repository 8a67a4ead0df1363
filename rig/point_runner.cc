#include "rig/point_runner.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <string>
#include <vector>

#include "core/analysis/multisine_fit.h"
#include "core/analysis/sine_fit.h"
#include "core/analysis/statistics.h"
#include "core/common/format.h"
#include "core/kinematics/pose_predictor.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/rotation.h"
#include "core/math/units.h"
#include "core/motion/pivot.h"
#include "core/motion/spline.h"

namespace conelab::rig {
namespace {

constexpr double kLatencyTail_s = 0.2;

// Which axes a motion excites, at which frequency.
struct AxisPlan {
  std::optional<double> roll_hz, pitch_hz;
};

AxisPlan AxesOf(const MotionSpec& m) {
  if (const auto* d = std::get_if<DualFrequencyCone>(&m)) return {d->frequency_x_hz, d->frequency_y_hz};
  if (const auto* s = std::get_if<TurntableSwing>(&m)) {
    if (s->axis == SwingAxis::kRoll) return {s->frequency_hz, std::nullopt};
    return {std::nullopt, s->frequency_hz};
  }
  const double f = FastestFrequency(m);
  return {f, f};
}

constexpr double kDbPerNeper = 20.0 / 2.302585092994046;  // 20 / ln 10

// The components of one axis (core/analysis/multisine_fit.h): its own frequency first, then the
// other axis's (a dual cone's cross-coupling) and the harmonics and intermodulation products the
// window can resolve. Each axis has its own set: two frequencies too close for the window to tell
// apart are each fitted at their own axis.
std::vector<double> AxisComponents(double f_hz, std::optional<double> other_hz, double window_s) {
  std::vector<double> axes = {f_hz};
  if (other_hz) axes.push_back(*other_hz);
  return MotionComponents(axes, window_s);
}

// The fits over the window of one or two axes that share a component set (a classical cone's roll
// and pitch do: then they share the normal equations, one channel each): the commanded, the actual
// (platform) and the sensor's tilt.
class AxisFits {
 public:
  AxisFits(const std::vector<double>& frequencies, int channels, const Timeline& timeline)
      : f_(frequencies.front()),
        command_(frequencies, 1, channels, timeline.window_start_s,
                 timeline.window_start_s + timeline.window_s),
        actual_(frequencies, 1, channels, timeline.window_start_s,
                timeline.window_start_s + timeline.window_s),
        sensor_(frequencies, 1, channels, timeline.window_start_s,
                timeline.window_start_s + timeline.window_s, /*probes=*/true) {}

  void AddCommand(double t_s, const double* rad) { command_.Add(t_s, rad); }
  void AddActual(double t_s, const double* rad) { actual_.Add(t_s, rad); }
  void AddSensor(double t_s, const double* rad) { sensor_.Add(t_s, rad); }

  // The figures of each channel, named `axes[channel]`.
  Status Solve(const std::vector<const char*>& axes, const std::vector<double>& pose_u_rad,
               double time_skew_u_s, std::vector<AxisResult>* out) const {
    const StatusOr<MultiSineFit> command = command_.Solve(), actual = actual_.Solve(),
                                 sensor = sensor_.Solve();
    for (const auto* fit : {&command, &actual, &sensor}) {
      if (!fit->ok()) return fit->status().WithPrefix(std::string(axes.front()) + " axis");
    }
    for (size_t c = 0; c < axes.size(); ++c) {
      StatusOr<AxisResult> r = Figures(axes[c], command->channels[c], actual->channels[c],
                                       sensor->channels[c], pose_u_rad[c], time_skew_u_s);
      if (!r.ok()) return r.status();
      out->push_back(*r);
    }
    return Status::Ok();
  }

 private:
  StatusOr<AxisResult> Figures(const char* axis, const ChannelEstimate& cp,
                               const ChannelEstimate& ap, const ChannelEstimate& sp,
                               double pose_u_rad, double time_skew_u_s) const {
    const SineEstimate& c = cp.sines[0];
    const SineEstimate& a = ap.sines[0];
    const SineEstimate& s = sp.sines[0];
    if (!(a.amplitude > 0.0) || !(s.amplitude > 0.0)) {
      return FailedPrecondition(std::string(axis) +
                                " axis: zero amplitude, sensitivity undefined");
    }
    AxisResult r;
    r.frequency_hz = f_;
    r.command_amplitude_rad = c.amplitude;
    r.platform_amplitude_rad = a.amplitude;
    r.sensor_amplitude_rad = s.amplitude;
    r.sensitivity_db = 20.0 * std::log10(s.amplitude / a.amplitude);
    r.phase_rad = WrapAngle(s.phase_rad - a.phase_rad);
    r.platform_drift_rad_s = ap.drift_per_s;
    r.sensor_drift_rad_s = sp.drift_per_s;
    r.relative_drift_pct_s = 100.0 * (sp.drift_per_s - ap.drift_per_s) / a.amplitude;
    r.residual_rms_rad = sp.residual_rms;
    r.tracking_gain = c.amplitude > 0.0 ? a.amplitude / c.amplitude : 0.0;
    r.tracking_phase_rad = WrapAngle(a.phase_rad - c.phase_rad);
    r.tilt_offset_rad = sp.offset - ap.offset;
    // The budget. What the platform's fit leaves as residual is its real motion's ripple, which
    // the sensor rides too: it is common to both amplitudes and cancels in S, phase and V_p. The
    // fit term is the sensor's; the platform's measurement error is the pose term.
    r.sensitivity_u_db.fit = kDbPerNeper * s.amplitude_u / s.amplitude;
    r.sensitivity_u_db.fit_dof = s.noise_dof;
    r.sensitivity_u_db.pose = kDbPerNeper * pose_u_rad / a.amplitude;
    r.phase_u_rad.fit = s.phase_u_rad;
    r.phase_u_rad.fit_dof = s.noise_dof;
    r.phase_u_rad.pose = pose_u_rad / a.amplitude;
    r.phase_u_rad.time_skew = kTwoPi * f_ * time_skew_u_s;
    r.relative_drift_u_pct_s.fit = 100.0 * sp.drift_u_per_s / a.amplitude;
    r.tilt_offset_u_rad.fit = sp.offset_u;
    r.tilt_offset_u_rad.pose = pose_u_rad;
    return r;
  }

  double f_;
  MultiSineFitter command_, actual_, sensor_;
};

class PointAnalysis {
 public:
  PointAnalysis(const MotionSpec& motion, const Timeline& timeline, const ReferenceErrors& reference)
      : reference_(reference) {
    const AxisPlan plan = AxesOf(motion);
    std::vector<double> roll, pitch;
    if (plan.roll_hz) roll = AxisComponents(*plan.roll_hz, plan.pitch_hz, timeline.window_s);
    if (plan.pitch_hz) pitch = AxisComponents(*plan.pitch_hz, plan.roll_hz, timeline.window_s);
    if (plan.roll_hz && plan.pitch_hz && roll == pitch) {
      both_.emplace(roll, 2, timeline);
      return;
    }
    if (plan.roll_hz) roll_.emplace(roll, 1, timeline);
    if (plan.pitch_hz) pitch_.emplace(pitch, 1, timeline);
  }
  // The command is for the start of a cycle (t_command_s), the legs are measured at its end
  // (t_actual_s): each is fitted on its own time stamps, so the servo's real lag shows.
  void AddPlatform(double t_command_s, const TiltEstimate& command, double t_actual_s,
                   const TiltEstimate& actual) {
    const double c[2] = {command.roll_rad, command.pitch_rad};
    const double a[2] = {actual.roll_rad, actual.pitch_rad};
    if (both_) {
      both_->AddCommand(t_command_s, c);
      both_->AddActual(t_actual_s, a);
    }
    if (roll_) {
      roll_->AddCommand(t_command_s, &c[0]);
      roll_->AddActual(t_actual_s, &a[0]);
    }
    if (pitch_) {
      pitch_->AddCommand(t_command_s, &c[1]);
      pitch_->AddActual(t_actual_s, &a[1]);
    }
  }
  void AddSensor(const TiltReading& r) {
    const double y[2] = {r.roll_rad, r.pitch_rad};
    if (both_) both_->AddSensor(r.t_s, y);
    if (roll_) roll_->AddSensor(r.t_s, &y[0]);
    if (pitch_) pitch_->AddSensor(r.t_s, &y[1]);
  }
  StatusOr<PointResult> Finish(double simulated_s, long cycles) const {
    std::vector<AxisResult> roll, pitch;
    const double skew = reference_.time_skew_u_s;
    if (both_) {
      std::vector<AxisResult> axes;
      CONELAB_RETURN_IF_ERROR(both_->Solve({"roll", "pitch"},
                                           {reference_.roll_u_rad, reference_.pitch_u_rad}, skew,
                                           &axes));
      roll = {axes[0]};
      pitch = {axes[1]};
    }
    if (roll_) CONELAB_RETURN_IF_ERROR(roll_->Solve({"roll"}, {reference_.roll_u_rad}, skew, &roll));
    if (pitch_) {
      CONELAB_RETURN_IF_ERROR(pitch_->Solve({"pitch"}, {reference_.pitch_u_rad}, skew, &pitch));
    }
    PointResult out;
    if (!roll.empty()) out.roll = roll.front();
    if (!pitch.empty()) out.pitch = pitch.front();
    out.simulated_s = simulated_s;
    out.cycles = cycles;
    return out;
  }

 private:
  ReferenceErrors reference_;
  std::optional<AxisFits> both_, roll_, pitch_;  // both_: roll and pitch share one component set
};

// A rectangular distribution one count wide: its standard uncertainty.
constexpr double kRectangular = 0.28867513459481287;  // 1 / sqrt(12)

// The Stewart platform's reference errors: the leg encoders' resolution through the inverse of
// the leg Jacobian at home (columns: position, then rotation about x = roll and y = pitch).
ReferenceErrors StewartReference(const Platform& platform, const Inclinometer& inclinometer) {
  const StewartGeometry& g = platform.geometry();
  const Matrix6d inverse = LegJacobian(g, g.HomePose()).inverse();
  const double leg_u = kRectangular * platform.encoder_resolution_m();
  return {leg_u * inverse.row(3).norm(), leg_u * inverse.row(4).norm(), inclinometer.stamp_u_s()};
}

ReferenceErrors TurntableReference(const Turntable& table, const Inclinometer& inclinometer) {
  const double u = kRectangular * table.encoder_resolution_rad();
  return {u, u, inclinometer.stamp_u_s()};
}

// The tilt (ZYX roll, pitch) of a platform orientation.
TiltEstimate TiltOfPose(const Pose& pose) { return TiltOf(pose.q_BP); }

bool StopRequested(const PointObserver* observer) {
  return observer != nullptr && observer->stop != nullptr && observer->stop->load();
}

void Progress(const PointObserver* observer, long cycle, long cycles) {
  if (observer == nullptr || !observer->on_progress) return;
  const long step = std::max(1L, cycles / 100);
  if (cycle % step == 0 || cycle == cycles) {
    observer->on_progress(static_cast<double>(cycle) / static_cast<double>(cycles));
  }
}

bool WantsRaw(const PointObserver* observer) { return observer != nullptr && observer->on_imu; }

Status DrainTilt(Inclinometer& inclinometer, std::vector<TiltReading>* buffer,
                 PointAnalysis* analysis, const PointObserver* observer, bool raw) {
  buffer->clear();
  CONELAB_RETURN_IF_ERROR(inclinometer.Read(buffer));
  for (const TiltReading& r : *buffer) {
    analysis->AddSensor(r);
    if (observer != nullptr && observer->on_tilt) observer->on_tilt(r);
  }
  if (raw) {
    thread_local std::vector<ImuSample> samples;
    samples.clear();
    CONELAB_RETURN_IF_ERROR(inclinometer.ReadRaw(&samples));
    for (const ImuSample& s : samples) observer->on_imu(s);
  }
  return Status::Ok();
}

// The common end of a servo cycle: analysis, observer, the device's readings, progress.
Status EndCycle(const CycleSample& sample, double t_command_s, Inclinometer& inclinometer,
                std::vector<TiltReading>* readings, PointAnalysis* analysis,
                const PointObserver* observer, bool raw, long cycle, long cycles) {
  analysis->AddPlatform(t_command_s, TiltOfPose(sample.commanded), sample.t_s,
                        TiltOfPose(sample.actual));
  if (observer != nullptr && observer->on_cycle) observer->on_cycle(sample);
  CONELAB_RETURN_IF_ERROR(DrainTilt(inclinometer, readings, analysis, observer, raw));
  Progress(observer, cycle, cycles);
  return Status::Ok();
}

// The common end of a point: the rig and the device deactivated, then the verdict.
StatusOr<PointResult> EndPoint(Lifecycle& rig, Inclinometer& inclinometer, const Status& result,
                               bool stopped, const PointAnalysis& analysis, long cycles, double dt) {
  (void)rig.Deactivate();
  (void)inclinometer.Deactivate();
  if (!result.ok()) return result;
  if (stopped) return Status(StatusCode::kCancelled, "point stopped; the rig is home");
  return analysis.Finish(static_cast<double>(cycles) * dt, cycles);
}

// Checks each planned leg command against the platform's stroke, speed and acceleration limits
// (speed and acceleration as backward differences of the plan; the tolerance covers the fine
// interpolation's error against the analytic capability envelope), and after a violation
// limits the commands actually sent.
class CommandLimits {
 public:
  // The runner's guard allows 2 % over the speed and acceleration limits (the spline's
  // interpolation error against the analytic envelope, and a stop's ramp from a phase the plan did
  // not foresee); the submission check holds the plan to the limits themselves, so that what it
  // accepts never trips the guard, stopped or not.
  static constexpr double kGuardTolerance = 1.02;
  static constexpr double kPlanTolerance = 1.0;

  CommandLimits(const StewartGeometry& g, double dt, const LegVector& home,
                double tolerance = kGuardTolerance)
      : g_(g), dt_(dt), tolerance_(tolerance), planned_(home), rate_(LegVector::Zero()),
        sent_(home), sent_rate_(LegVector::Zero()) {}

  // "" when the planned `legs` may be sent, otherwise which limit they break.
  std::string Check(const LegVector& legs, double t_s) {
    const LegVector rate = (legs - planned_) / dt_;
    const LegVector acceleration = (rate - rate_) / dt_;
    planned_ = legs;
    rate_ = rate;
    for (int i = 0; i < kLegCount; ++i) {
      // The messages are built only on a violation: this runs every servo cycle.
      const bool stroke_ok = legs[i] >= g_.leg_min_m && legs[i] <= g_.leg_max_m;
      const bool speed_ok = std::abs(rate[i]) <= tolerance_ * g_.leg_speed_max_m_s;
      const bool acceleration_ok =
          std::abs(acceleration[i]) <= tolerance_ * g_.leg_acceleration_max_m_s2;
      if (stroke_ok && speed_ok && acceleration_ok) continue;
      const std::string leg = "command limit: leg " + std::to_string(i + 1);
      const std::string at = " at t = " + FormatNumber(t_s) + " s";
      if (!stroke_ok) {
        return leg + " length " + FormatNumber(legs[i]) + " m is outside its stroke [" +
               FormatNumber(g_.leg_min_m) + ", " + FormatNumber(g_.leg_max_m) + "] m" + at;
      }
      if (!speed_ok) {
        return leg + " speed " + FormatNumber(std::abs(rate[i])) + " m/s exceeds " +
               FormatNumber(g_.leg_speed_max_m_s) + " m/s" + at;
      }
      return leg + " acceleration " + FormatNumber(std::abs(acceleration[i])) + " m/s^2 exceeds " +
             FormatNumber(g_.leg_acceleration_max_m_s2) + " m/s^2" + at;
    }
    return "";
  }

  void StartLimiting() { limiting_ = true; }
  // The last command sent is `target` and the legs stand still.
  bool AtRest(const LegVector& target) const {
    return (sent_ - target).cwiseAbs().maxCoeff() < 1e-9 && sent_rate_.cwiseAbs().maxCoeff() < 1e-9;
  }
  bool limiting() const { return limiting_; }

  // The next command towards `target` within speed and acceleration (braking in time to stop
  // at the target) and within the stroke.
  LegVector Track(const LegVector& target) const {
    const double v_max = g_.leg_speed_max_m_s;
    const double a_max = g_.leg_acceleration_max_m_s2;
    LegVector out;
    for (int i = 0; i < kLegCount; ++i) {
      const double error = std::clamp(target[i], g_.leg_min_m, g_.leg_max_m) - sent_[i];
      const double reach = std::min({v_max, std::sqrt(2.0 * a_max * std::abs(error)),
                                     std::abs(error) / dt_});
      const double wanted = std::copysign(reach, error);
      const double rate = sent_rate_[i] + std::clamp(wanted - sent_rate_[i], -a_max * dt_, a_max * dt_);
      out[i] = std::clamp(sent_[i] + std::clamp(rate, -v_max, v_max) * dt_, g_.leg_min_m, g_.leg_max_m);
    }
    return out;
  }

  void Sent(const LegVector& legs, const LegVector& rates) {
    sent_ = legs;
    sent_rate_ = rates;
  }

 private:
  const StewartGeometry& g_;
  double dt_;
  double tolerance_;
  LegVector planned_;
  LegVector rate_;
  LegVector sent_;
  LegVector sent_rate_;
  bool limiting_ = false;
};

// "" when every measured leg is inside its stroke widened by `margin_m`, else which is not. Checked
// every cycle, independently of what was commanded: a leg that drifts beyond its travel (a
// slipping encoder, a runaway drive) stops the motion even if the command is in range.
std::string OutsideStroke(const StewartGeometry& g, const LegVector& measured, double margin_m) {
  for (int i = 0; i < kLegCount; ++i) {
    if (measured[i] >= g.leg_min_m - margin_m && measured[i] <= g.leg_max_m + margin_m) continue;
    return "leg " + std::to_string(i + 1) + " measured length " + FormatNumber(measured[i]) +
           " m is outside its stroke [" + FormatNumber(g.leg_min_m) + ", " +
           FormatNumber(g.leg_max_m) + "] m by more than " + FormatNumber(margin_m) + " m";
  }
  return "";
}

// The watchdog's verdict on one cycle's leg measurements against the commands sent: "" when they
// can be trusted. A tracking error within the rig's own bound (only the point's tighter one
// exceeded) sets `own_bound_only`: the point's choice, not a fault of the rig.
std::string MeasurementFault(const StewartGeometry& g, const TestPointSpec& spec, const Status& read,
                             double t_measured, double last_measured_s, const LegVector& measured,
                             const LegVector& legs, bool* own_bound_only) {
  if (!read.ok()) return "leg measurements lost: " + read.message();
  if (!(t_measured > last_measured_s)) {
    return "leg measurements stopped arriving (time stamp " + FormatNumber(t_measured) + " s)";
  }
  if (std::string outside = OutsideStroke(g, measured, spec.stroke_margin_m); !outside.empty()) {
    return outside;
  }
  const LegVector error = (measured - legs).cwiseAbs();
  int worst = 0;
  error.maxCoeff(&worst);
  if (error[worst] <= spec.max_tracking_error_m) return "";
  *own_bound_only = error[worst] <= spec.rig_max_tracking_error_m;
  return "leg " + std::to_string(worst + 1) + " tracking error " + FormatNumber(error[worst]) +
         " m exceeds " + FormatNumber(spec.max_tracking_error_m) + " m";
}

// One cycle's leg measurements and the actual pose from them (forward kinematics from the
// predicted pose); the watchdog's fault, or "" when both can be trusted.
std::string ReadActualPose(Platform& platform, const TestPointSpec& spec, const LegVector& legs,
                           double last_measured_s, const PosePredictor& predictor,
                           LegVector* measured, double* t_measured, FkResult* fk,
                           bool* own_bound_only) {
  const StewartGeometry& g = platform.geometry();
  const Status read = platform.ReadLegs(measured, t_measured);
  std::string fault = MeasurementFault(g, spec, read, *t_measured, last_measured_s, *measured,
                                       legs, own_bound_only);
  if (!fault.empty()) return fault;
  *fk = ForwardKinematics(g, *measured, predictor.Predict());
  if (!fk->ok()) return "actual pose lost: " + FkFailureStatus(*fk).message();
  return "";
}

// A point the watchdog stopped: ABORTED (the rig's fault, latched) or, when only the point's
// tighter tracking bound was exceeded, FAILED_PRECONDITION (the point's own choice).
Status WatchdogStop(const std::string& fault, bool own_bound_only, const TestPointSpec& spec) {
  if (own_bound_only) {
    return FailedPrecondition("watchdog: " + fault + " (the point's own bound; the rig's is " +
                              FormatNumber(spec.rig_max_tracking_error_m) +
                              " m); the platform ramped home");
  }
  return Status(StatusCode::kAborted, "watchdog: " + fault + "; the platform ramped home");
}

// The leg commands of a Stewart point, cycle by cycle: the motion program inside its ramps, about
// the pivot, interpolated by the spline from the coarse program points, through inverse
// kinematics. The runner and the submission check (CheckStewartCommands) use this one generator,
// so what is checked at submission is exactly what runs.
class CommandGenerator {
 public:
  CommandGenerator(const StewartGeometry& g, const TestPointSpec& spec, const Timeline& timeline)
      : g_(g),
        coarse_period_s_(spec.coarse_period_s),
        program_(PlatformMotion(spec.motion),
                 RampTiming{timeline.ramp_s, timeline.settle_s + timeline.window_s + timeline.tail_s,
                            timeline.ramp_s}),
        spline_(CoarsePose{&program_, g.HomePose().p_BP_B, spec.pivot_P}, spec.coarse_period_s) {}

  // The command for rig time t_s (t_s must not decrease between calls).
  void At(double t_s, Pose* command, LegVector* legs) {
    const Eigen::Matrix<double, 7, 1> v = spline_.Evaluate(t_s).value;
    command->p_BP_B = v.head<3>();
    command->q_BP = Eigen::Quaterniond(v[3], v[4], v[5], v[6]).normalized();
    *legs = InverseKinematics(g_, *command);
  }

  // Ramps home from rig time t_s (the spline has fetched program points up to two coarse periods
  // ahead: the stop begins after them). Returns the time the platform is home.
  double Stop(double t_s) { return program_.BeginRampOut(t_s + 2 * coarse_period_s_); }

 private:
  // Coarse points: the pose as 7 numbers (position, quaternion w x y z).
  struct CoarsePose {
    const MotionProgram* program;
    Eigen::Vector3d p_home;
    Eigen::Vector3d pivot_P;
    Eigen::Matrix<double, 7, 1> operator()(double t_s) const {
      const Pose pose = PoseAboutPivot(program->Evaluate(t_s), p_home, pivot_P).pose;
      Eigen::Matrix<double, 7, 1> v;
      v << pose.p_BP_B, pose.q_BP.w(), pose.q_BP.x(), pose.q_BP.y(), pose.q_BP.z();
      return v;
    }
  };

  const StewartGeometry& g_;
  double coarse_period_s_;
  MotionProgram program_;
  CoarseFineInterpolator<7, CoarsePose> spline_;
};

}  // namespace

double Uncertainty::Combined() const {
  const double random = std::max(type_a, fit);
  return std::sqrt(random * random + pose * pose + time_skew * time_skew);
}

double Uncertainty::EffectiveDof() const {
  // A mean (Type A counted: n - 1 degrees of freedom) takes Type A's, whichever of the two
  // random terms is the larger: the replicates' scatter is the direct estimate, and a factor
  // that jumped between 2 and 13.97 as two close terms swapped would make no sense.
  const bool mean = std::isfinite(type_a_dof);
  const double random = std::max(type_a, fit), dof = mean ? type_a_dof : fit_dof;
  if (!(random > 0.0) || !std::isfinite(dof)) return std::numeric_limits<double>::infinity();
  const double combined = Combined();
  return combined * combined * combined * combined / (random * random * random * random / dof);
}

double Uncertainty::CoverageFactor() const { return CoverageFactor95(EffectiveDof()); }

Timeline TimelineOf(const TestPointSpec& spec) {
  const double period = 1.0 / SlowestFrequency(spec.motion);
  Timeline t;
  t.ramp_s = spec.ramp_s.value_or(std::clamp(period, 1.0, 10.0));
  t.settle_s = spec.settle_s.value_or(std::max(1.0, period));
  t.window_start_s = t.ramp_s + t.settle_s;
  t.window_s = spec.periods * period;
  t.tail_s = kLatencyTail_s;
  t.total_s = t.window_start_s + t.window_s + t.tail_s + t.ramp_s;
  return t;
}

Status ValidateTestPoint(const TestPointSpec& spec) {
  CONELAB_RETURN_IF_ERROR(ValidateMotion(spec.motion));
  if (spec.periods < 1 || spec.periods > 10000) {
    return InvalidArgument("periods must be in [1, 10000], got " + std::to_string(spec.periods));
  }
  if (spec.settle_s && !(std::isfinite(*spec.settle_s) && *spec.settle_s >= 0.0 &&
                         *spec.settle_s <= 3600.0)) {
    return InvalidArgument("settle_s must be in [0, 3600] s, got " + FormatNumber(*spec.settle_s));
  }
  if (spec.ramp_s && !(std::isfinite(*spec.ramp_s) && *spec.ramp_s > 0.0 && *spec.ramp_s <= 600.0)) {
    return InvalidArgument("ramp_s must be in (0, 600] s, got " + FormatNumber(*spec.ramp_s));
  }
  if (!spec.pivot_P.allFinite()) return InvalidArgument("pivot must be finite");
  if (!(spec.max_tracking_error_m > 0.0 && spec.max_tracking_error_m <= 1.0)) {
    return InvalidArgument("max_tracking_error_m must be in (0, 1] m, got " +
                           FormatNumber(spec.max_tracking_error_m));
  }
  if (!(spec.stroke_margin_m >= 0.0 && spec.stroke_margin_m <= 0.01)) {
    return InvalidArgument("stroke_margin_m must be in [0, 0.01] m, got " +
                           FormatNumber(spec.stroke_margin_m));
  }
  if (!(spec.coarse_period_s > 0.0 && spec.coarse_period_s <= 0.05)) {
    return InvalidArgument("coarse_period_s must be in (0, 0.05] s");
  }
  return Status::Ok();
}

// Every command is checked before it is sent: stroke, speed and acceleration of each leg. After a
// violation the motion ramps home as after a watchdog stop, and every command from then on goes
// through a speed- and acceleration-limited tracker of the plan. A stop's own ramp (its envelope
// is the plan's times a decay) can ask for a few per cent more acceleration than the plan near a
// ramp: then the tracker takes it home inside the limits, and the stop stays a stop, not a fault.
StatusOr<PointResult> RunStewartPoint(Platform& platform, Inclinometer& inclinometer,
                                      const TestPointSpec& spec, const PointObserver* observer) {
  CONELAB_RETURN_IF_ERROR(ValidateTestPoint(spec));
  CONELAB_RETURN_IF_ERROR(platform.BringUp());
  CONELAB_RETURN_IF_ERROR(inclinometer.BringUp());
  const bool raw = WantsRaw(observer) && inclinometer.EnableRaw().ok();
  const StewartGeometry& g = platform.geometry();
  const double dt = platform.servo_period_s();
  const Timeline timeline = TimelineOf(spec);
  CommandGenerator generator(g, spec, timeline);
  PointAnalysis analysis(spec.motion, timeline, StewartReference(platform, inclinometer));
  long cycles = std::lround(timeline.total_s / dt);
  bool stopped = false;

  Pose actual = g.HomePose();
  PosePredictor predictor(actual);
  std::string watchdog_fault;
  bool own_bound_only = false;  // the fault is the point's tighter tracking bound alone
  double last_measured_s = -std::numeric_limits<double>::infinity();
  LegVector previous_command = InverseKinematics(g, actual);
  const LegVector home_legs = previous_command;
  CommandLimits limits(g, dt, previous_command);
  const long max_cycles = cycles + std::lround(30.0 / dt);
  LegVector measured;
  std::vector<TiltReading> readings;
  readings.reserve(64);
  // Ramps home from rig time t; the spline's look-ahead points follow the new envelope.
  auto stop_at = [&](double t) {
    stopped = true;
    cycles = std::min(cycles, std::lround(generator.Stop(t) / dt) + 1);
  };
  Status result = Status::Ok();
  for (long k = 0; k < cycles && result.ok(); ++k) {
    const double t = static_cast<double>(k) * dt;
    if (!stopped && StopRequested(observer)) stop_at(t);
    Pose command;
    LegVector legs;
    generator.At(t, &command, &legs);
    // Every command is checked before it is sent (see above).
    if (!limits.limiting()) {
      const std::string limit = limits.Check(legs, t);
      if (!limit.empty()) {
        limits.StartLimiting();
        if (watchdog_fault.empty() && !stopped) {
          watchdog_fault = limit;
          stop_at(t);
        }
      }
    }
    if (limits.limiting()) {
      legs = limits.Track(legs);
      // The tracker lags the plan: the run goes on until the platform is at rest at home
      // (bounded: at most 30 s more).
      if (k + 1 == cycles && !limits.AtRest(home_legs) && cycles < max_cycles) ++cycles;
    }
    const LegVector rates = (legs - previous_command) / dt;
    previous_command = legs;
    limits.Sent(legs, rates);
    result = platform.Command(legs, rates);
    if (!result.ok()) break;
    double t_measured = 0.0;
    FkResult fk;
    // The watchdog: any fault stops the motion; the platform is commanded home along the ramp
    // (the commands come from the motion program, not from the measurements).
    const std::string fault = ReadActualPose(platform, spec, legs, last_measured_s, predictor,
                                             &measured, &t_measured, &fk, &own_bound_only);
    if (!fault.empty()) {
      if (watchdog_fault.empty()) {
        watchdog_fault = fault + " at t = " + FormatNumber(t) + " s";
        stop_at(t);
      }
      Progress(observer, k + 1, cycles);
      continue;  // no analysis without a trustworthy actual pose
    }
    last_measured_s = t_measured;
    actual = fk.pose;
    predictor.Push(actual);
    result = EndCycle({t_measured, command, actual, legs, measured}, t, inclinometer, &readings,
                      &analysis, observer, raw, k + 1, cycles);
  }
  if (result.ok() && !watchdog_fault.empty()) {
    (void)platform.Deactivate();
    (void)inclinometer.Deactivate();
    return WatchdogStop(watchdog_fault, own_bound_only, spec);
  }
  return EndPoint(platform, inclinometer, result, stopped, analysis, cycles, dt);
}

Status CheckStewartCommands(const StewartGeometry& g, const TestPointSpec& spec,
                            double servo_period_s, const std::function<bool()>& cancelled) {
  CONELAB_RETURN_IF_ERROR(ValidateTestPoint(spec));
  if (!(servo_period_s > 0.0)) return InvalidArgument("servo period must be positive");
  const Timeline timeline = TimelineOf(spec);
  CommandGenerator generator(g, spec, timeline);
  CommandLimits limits(g, servo_period_s, InverseKinematics(g, g.HomePose()),
                       CommandLimits::kPlanTolerance);
  const long cycles = std::lround(timeline.total_s / servo_period_s);
  Pose command;
  LegVector legs;
  for (long k = 0; k < cycles; ++k) {
    if (cancelled && k % 8192 == 0 && cancelled()) {
      return Status(StatusCode::kCancelled, "the plan check was stopped");
    }
    const double t = static_cast<double>(k) * servo_period_s;
    generator.At(t, &command, &legs);
    const std::string limit = limits.Check(legs, t);
    if (!limit.empty()) return OutOfRange(limit);
  }
  return Status::Ok();
}

StatusOr<PointResult> RunTurntablePoint(Turntable& table, Inclinometer& inclinometer,
                                        const TestPointSpec& spec, const PointObserver* observer) {
  CONELAB_RETURN_IF_ERROR(ValidateTestPoint(spec));
  const auto* swing = std::get_if<TurntableSwing>(&spec.motion);
  if (swing == nullptr) return InvalidArgument("a turntable runs turntable swings only");
  CONELAB_RETURN_IF_ERROR(table.BringUp());
  CONELAB_RETURN_IF_ERROR(inclinometer.BringUp());
  const bool raw = WantsRaw(observer) && inclinometer.EnableRaw().ok();
  const double dt = table.servo_period_s();
  const Timeline timeline = TimelineOf(spec);
  MotionProgram program(spec.motion,
                        RampTiming{timeline.ramp_s,
                                   timeline.settle_s + timeline.window_s + timeline.tail_s,
                                   timeline.ramp_s});
  PointAnalysis analysis(spec.motion, timeline, TurntableReference(table, inclinometer));
  long cycles = std::lround(timeline.total_s / dt);
  bool stopped = false;
  // Axis 0 is the outer (pitch) axis, axis 1 the inner (roll) axis.
  const int axis = swing->axis == SwingAxis::kRoll ? 1 : 0;
  std::vector<TiltReading> readings;
  readings.reserve(64);
  Status result = Status::Ok();
  double previous_angle = 0.0;
  for (long k = 0; k < cycles && result.ok(); ++k) {
    const double t = static_cast<double>(k) * dt;
    if (!stopped && StopRequested(observer)) {
      stopped = true;
      cycles = std::min(cycles, std::lround(program.BeginRampOut(t) / dt) + 1);
    }
    const EulerZyx e = EulerZyxFromQuaternion(program.Evaluate(t).q_WB);
    const double angle = swing->axis == SwingAxis::kRoll ? e.roll_rad : e.pitch_rad;
    Eigen::Vector2d setpoint = Eigen::Vector2d::Zero(), rate = Eigen::Vector2d::Zero();
    setpoint[axis] = angle;
    rate[axis] = (angle - previous_angle) / dt;
    previous_angle = angle;
    result = table.Command(setpoint, rate);
    if (!result.ok()) break;
    Eigen::Vector2d measured;
    double t_measured = 0.0;
    result = table.ReadAngles(&measured, &t_measured);
    if (!result.ok()) break;
    Pose command, actual;
    command.q_BP = QuaternionFromEulerZyx({setpoint[1], setpoint[0], 0.0});
    actual.q_BP = QuaternionFromEulerZyx({measured[1], measured[0], 0.0});
    result = EndCycle({t_measured, command, actual, LegVector::Zero(), LegVector::Zero()}, t,
                      inclinometer, &readings, &analysis, observer, raw, k + 1, cycles);
  }
  return EndPoint(table, inclinometer, result, stopped, analysis, cycles, dt);
}

}  // namespace conelab::rig
