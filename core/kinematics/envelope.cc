#include "core/kinematics/envelope.h"

#include <algorithm>
#include <cmath>

#include "core/kinematics/stewart_kinematics.h"
#include "core/motion/pivot.h"

namespace conelab {
namespace {

// Sample times covering the motion's steady state.
struct SampleGrid {
  double step_s;
  int count;
};

SampleGrid GridFor(const MotionSpec& spec, int samples_per_period) {
  const double fast = FastestFrequency(spec), slow = SlowestFrequency(spec);
  // One period of a single-frequency motion; for two frequencies, four periods of the slower
  // component (the pattern's worst case recurs within a few beats), capped in count, with a
  // quarter of the samples per fast period (the peaks are still found to ~0.2 %).
  const bool dual = fast != slow;
  const double step = 1.0 / (fast * (dual ? std::max(32, samples_per_period / 4) : samples_per_period));
  const double window = dual ? 4.0 / slow : 1.0 / fast;
  // Clamped as a double: a very slow component makes window / step exceed any int, and
  // subnormal frequencies make it inf / inf (NaN, which std::clamp passes through).
  const double wanted = std::ceil(window / step);
  const int count = static_cast<int>(
      std::isnan(wanted) ? 16.0 * samples_per_period
                         : std::clamp(wanted, static_cast<double>(samples_per_period),
                                      16.0 * samples_per_period));
  return {step, count};
}

enum LimitIndex { kStrokeIndex = 0, kSpeedIndex = 1, kAccelerationIndex = 2 };

}  // namespace

std::string_view EnvelopeLimitName(EnvelopeLimit limit) {
  switch (limit) {
    case EnvelopeLimit::kStroke: return "stroke";
    case EnvelopeLimit::kLegSpeed: return "leg_speed";
    case EnvelopeLimit::kLegAcceleration: return "leg_acceleration";
    case EnvelopeLimit::kMotionRange: return "motion_range";
  }
  return "unknown";
}

namespace {

// The limits a scan is asked about, as a bit set of 1 << LimitIndex.
using LimitMask = unsigned;
constexpr LimitMask kWholeScan = 0;

// Samples the steady state and records the worst values. Once every limit in `wanted` has been
// broken the verdicts on them cannot change, so the scan stops there (the envelope's searches ask
// about one or a few limits; a broken one is usually found in the first quarter period);
// kWholeScan samples everything.
LimitCheck ScanLimits(const StewartGeometry& g, const MotionSpec& spec,
                      const Eigen::Vector3d& p_PC_P, int samples_per_period, LimitMask wanted) {
  const MotionSpec platform = PlatformMotion(spec);
  const SampleGrid grid = GridFor(platform, samples_per_period);
  const Eigen::Vector3d p_home = g.HomePose().p_BP_B;
  LimitCheck out;
  out.min_leg_m = std::numeric_limits<double>::infinity();
  out.max_leg_m = -std::numeric_limits<double>::infinity();
  LimitMask broken = 0;
  for (int k = 0; k < grid.count && (wanted == kWholeScan || (broken & wanted) != wanted); ++k) {
    const double t = k * grid.step_s;
    const PoseSample pose = PoseAboutPivot(EvaluateMotion(platform, t), p_home, p_PC_P);
    const LegMotion legs = LegMotionOf(g, pose);
    out.min_leg_m = std::min(out.min_leg_m, legs.length_m.minCoeff());
    out.max_leg_m = std::max(out.max_leg_m, legs.length_m.maxCoeff());
    out.max_speed_m_s = std::max(out.max_speed_m_s, legs.speed_m_s.cwiseAbs().maxCoeff());
    out.max_acceleration_m_s2 =
        std::max(out.max_acceleration_m_s2, legs.acceleration_m_s2.cwiseAbs().maxCoeff());
    if (!(out.min_leg_m >= g.leg_min_m && out.max_leg_m <= g.leg_max_m)) broken |= 1u << kStrokeIndex;
    if (!(out.max_speed_m_s <= g.leg_speed_max_m_s)) broken |= 1u << kSpeedIndex;
    if (!(out.max_acceleration_m_s2 <= g.leg_acceleration_max_m_s2)) broken |= 1u << kAccelerationIndex;
  }
  out.stroke_ok = out.min_leg_m >= g.leg_min_m && out.max_leg_m <= g.leg_max_m;
  out.speed_ok = out.max_speed_m_s <= g.leg_speed_max_m_s;
  out.acceleration_ok = out.max_acceleration_m_s2 <= g.leg_acceleration_max_m_s2;
  return out;
}

}  // namespace

LimitCheck CheckSteadyStateLimits(const StewartGeometry& g, const MotionSpec& spec,
                                  const Eigen::Vector3d& p_PC_P, int samples_per_period) {
  // Every sample: the worst values are reported, not only the verdicts.
  return ScanLimits(g, spec, p_PC_P, samples_per_period, kWholeScan);
}

EnvelopeResult CapabilityEnvelope(const StewartGeometry& g, const MotionSpec& spec,
                                  const Eigen::Vector3d& p_PC_P, const EnvelopeOptions& options) {
  // The verdicts at one amplitude; those outside `wanted` may be left true.
  auto verdicts = [&](double amplitude_rad, LimitMask wanted) {
    const LimitCheck c = ScanLimits(g, WithAmplitude(spec, amplitude_rad), p_PC_P,
                                    options.samples_per_period, wanted);
    return std::array<bool, 3>{c.stroke_ok, c.speed_ok, c.acceleration_ok};
  };

  // Coarse scan: for each limit, the last passing and first failing amplitude.
  std::array<double, 3> pass{0.0, 0.0, 0.0};
  std::array<double, 3> fail{-1.0, -1.0, -1.0};
  int open = 3;
  for (double a = options.scan_step_rad; open > 0; a += options.scan_step_rad) {
    const double amplitude = std::min(a, kMaxConeAngle_rad);
    LimitMask still_open = 0;
    for (size_t i = 0; i < 3; ++i) {
      if (fail[i] < 0.0) still_open |= 1u << i;
    }
    const auto ok = verdicts(amplitude, still_open);
    for (size_t i = 0; i < 3; ++i) {
      if (fail[i] >= 0.0) continue;
      if (ok[i]) {
        pass[i] = amplitude;
      } else {
        fail[i] = amplitude;
        --open;
      }
    }
    if (amplitude >= kMaxConeAngle_rad) break;
    // A limit still passing here allows at least this amplitude, more than a broken one can.
    if (!options.every_limit && open < 3) break;
  }

  // Bisection inside each bracket; without every_limit, only inside the brackets that may hold
  // the smallest maximum (a bracket starting at or above another's end cannot).
  double first_fail = kMaxConeAngle_rad;
  for (size_t i = 0; i < 3; ++i) {
    if (fail[i] >= 0.0) first_fail = std::min(first_fail, fail[i]);
  }
  std::array<double, 3> best{};
  for (size_t i = 0; i < 3; ++i) {
    // Never broken: the scan's last amplitude (kMaxConeAngle_rad when it ran to the end).
    if (fail[i] < 0.0 || (!options.every_limit && pass[i] >= first_fail)) {
      best[i] = pass[i];
      continue;
    }
    double lo = pass[i], hi = fail[i];
    while (hi - lo > options.resolution_rad) {
      const double mid = 0.5 * (lo + hi);
      (verdicts(mid, 1u << i)[i] ? lo : hi) = mid;
    }
    best[i] = lo;
  }

  EnvelopeResult result;
  result.stroke_max_rad = best[kStrokeIndex];
  result.leg_speed_max_rad = best[kSpeedIndex];
  result.leg_acceleration_max_rad = best[kAccelerationIndex];
  const auto min_it = std::min_element(best.begin(), best.end());
  result.max_amplitude_rad = *min_it;
  if (fail[static_cast<size_t>(min_it - best.begin())] < 0.0) {
    result.limiting = EnvelopeLimit::kMotionRange;
  } else {
    constexpr EnvelopeLimit kByIndex[] = {EnvelopeLimit::kStroke, EnvelopeLimit::kLegSpeed,
                                          EnvelopeLimit::kLegAcceleration};
    result.limiting = kByIndex[min_it - best.begin()];
  }
  return result;
}

}  // namespace conelab
