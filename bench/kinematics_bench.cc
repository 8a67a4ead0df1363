// Hot paths of the kinematics: inverse kinematics, forward kinematics warm-started from the
// previous servo cycle's pose (the rig's case), and cold from home. Iteration counts are reported
// as counters (median and p99 over the benchmark's poses).
#include <algorithm>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/kinematics/envelope.h"
#include "core/kinematics/stewart_kinematics.h"
#include "core/math/units.h"
#include "core/motion/motion.h"
#include "core/motion/pivot.h"

namespace conelab {
namespace {

// Poses of a 10 deg, 1 Hz cone sampled at 1 kHz (one period).
std::vector<Pose> ConePoses(const StewartGeometry& g) {
  std::vector<Pose> poses;
  const MotionSpec cone = ClassicalCone{DegToRad(10.0), 1.0};
  for (int k = 0; k < 1000; ++k) {
    poses.push_back(PoseAboutPivot(EvaluateMotion(cone, k * 1e-3), g.HomePose().p_BP_B,
                                   Eigen::Vector3d(0, 0, 0.1)).pose);
  }
  return poses;
}

void ReportIterations(benchmark::State& state, std::vector<int> iterations) {
  std::sort(iterations.begin(), iterations.end());
  state.counters["iters_median"] = iterations[iterations.size() / 2];
  state.counters["iters_p99"] = iterations[iterations.size() * 99 / 100];
}

void BM_InverseKinematics(benchmark::State& state) {
  const StewartGeometry g = DefaultGeometry();
  const std::vector<Pose> poses = ConePoses(g);
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(InverseKinematics(g, poses[k]));
    k = (k + 1) % poses.size();
  }
}
BENCHMARK(BM_InverseKinematics);

void BM_ForwardKinematicsWarm(benchmark::State& state) {
  const StewartGeometry g = DefaultGeometry();
  const std::vector<Pose> poses = ConePoses(g);
  std::vector<LegVector> legs;
  for (const Pose& p : poses) legs.push_back(InverseKinematics(g, p));
  std::vector<int> iterations;
  size_t k = 1;
  for (auto _ : state) {
    const FkResult r = ForwardKinematics(g, legs[k], poses[k - 1]);
    benchmark::DoNotOptimize(r);
    if (iterations.size() < 100000) iterations.push_back(r.iterations);
    k = k + 1 < poses.size() ? k + 1 : 1;
  }
  ReportIterations(state, iterations);
}
BENCHMARK(BM_ForwardKinematicsWarm);

void BM_ForwardKinematicsColdFromHome(benchmark::State& state) {
  const StewartGeometry g = DefaultGeometry();
  const std::vector<Pose> poses = ConePoses(g);
  std::vector<LegVector> legs;
  for (const Pose& p : poses) legs.push_back(InverseKinematics(g, p));
  std::vector<int> iterations;
  size_t k = 0;
  for (auto _ : state) {
    const FkResult r = ForwardKinematics(g, legs[k], g.HomePose());
    benchmark::DoNotOptimize(r);
    if (iterations.size() < 100000) iterations.push_back(r.iterations);
    k = (k + 1) % poses.size();
  }
  ReportIterations(state, iterations);
}
BENCHMARK(BM_ForwardKinematicsColdFromHome);

// The envelope search behind an automatic cone angle: a 1 Hz classical cone, and a dual cone
// (0.5 Hz and 2 Hz) whose steady state spans four slow periods.
void BM_CapabilityEnvelope(benchmark::State& state, MotionSpec motion) {
  const StewartGeometry g = DefaultGeometry();
  for (auto _ : state) {
    benchmark::DoNotOptimize(CapabilityEnvelope(g, motion, Eigen::Vector3d(0, 0, 0.1)));
  }
}
BENCHMARK_CAPTURE(BM_CapabilityEnvelope, classical_1hz, MotionSpec(ClassicalCone{0.0, 1.0}))
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_CapabilityEnvelope, dual_0p5_2hz, MotionSpec(DualFrequencyCone{0.0, 2.0, 0.5}))
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace conelab
