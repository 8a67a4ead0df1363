// Hot paths of the digital twin: one simulated servo cycle (six servo cascades at 8 kHz, forward
// kinematics of the true legs, sensor truth, the bw-vg500 device), one whole test point (the
// runner: spline, inverse kinematics, twin, forward kinematics of the encoders, analysis), and
// the paper-classical campaign with five replicates on every core.
#include <thread>

#include <benchmark/benchmark.h>

#include "core/kinematics/stewart_kinematics.h"
#include "core/math/units.h"
#include "rig/plan.h"
#include "rig/campaign.h"
#include "rig/twin/twin_rig.h"
#include "rig/twin/simulated_rig.h"
#include "rig/twin/simulation.h"

namespace conelab::rig {
namespace {

void BM_ServoCycle(benchmark::State& state) {
  StewartTwinConfig c;
  c.device = *ParseDeviceProfile("bw-vg500");
  c.device_warmup_s = 0.0;
  SimulatedStewartRig rig(c);
  (void)rig.platform().BringUp();
  (void)rig.inclinometer().BringUp();
  const StewartGeometry& g = rig.platform().geometry();
  std::vector<LegVector> commands;
  for (int k = 0; k < 1000; ++k) {
    Pose p = g.HomePose();
    p.q_BP = QuaternionFromEulerZyx({0.05 * std::cos(kTwoPi * k / 1000.0), 0.05 * std::sin(kTwoPi * k / 1000.0), 0});
    commands.push_back(InverseKinematics(g, p));
  }
  std::vector<TiltReading> readings;
  size_t k = 0;
  for (auto _ : state) {
    (void)rig.platform().Command(commands[k], LegVector::Zero());
    readings.clear();
    (void)rig.inclinometer().Read(&readings);
    benchmark::DoNotOptimize(readings.data());
    k = (k + 1) % commands.size();
  }
  state.counters["realtime_x"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * 1e-3, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ServoCycle);

void BM_TestPoint(benchmark::State& state) {
  SimulatedPoint s;
  s.point.motion = ClassicalCone{DegToRad(4.0), 4.0};
  s.point.periods = 40;
  s.device = *ParseDeviceProfile("bw-vg500");
  double simulated = 0.0;
  for (auto _ : state) {
    const StatusOr<PointResult> r = RunSimulatedPoint(s);
    simulated += r->simulated_s;
    benchmark::DoNotOptimize(r->roll->sensitivity_db);
  }
  // Simulated seconds per wall-clock second, including the device's 60 s warm-up at rest.
  state.counters["realtime_x"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TestPoint)->Unit(benchmark::kMillisecond);

// Submission-time planning: every point's envelope search (automatic angles) and the check of
// every servo cycle's command (ramp-in, steady state, ramp-out) — what a SubmitCampaign waits for.
void BM_PlanPreset(benchmark::State& state, const char* preset) {
  const v1::CampaignSpec spec = *PresetCampaign(preset);
  for (auto _ : state) {
    const StatusOr<Campaign> campaign = PlanCampaign(spec, rig::TwinCapabilities());
    benchmark::DoNotOptimize(campaign.ok());
  }
  state.counters["points"] = spec.points_size();
}
BENCHMARK_CAPTURE(BM_PlanPreset, paper_classical, "paper-classical")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PlanPreset, paper_dual, "paper-dual")->Unit(benchmark::kMillisecond);

void BM_PaperClassicalCampaign(benchmark::State& state) {
  const StatusOr<Campaign> campaign =
      PlanCampaign(*PresetCampaign("paper-classical"), rig::TwinCapabilities());
  const int jobs = static_cast<int>(std::thread::hardware_concurrency());
  for (auto _ : state) {
    TwinRig twin({});
    const StatusOr<CampaignResult> r = RunCampaign(twin, *campaign, jobs, nullptr);
    benchmark::DoNotOptimize(r->simulated_s);
    state.counters["simulated_s"] = r->simulated_s;
  }
  state.counters["jobs"] = jobs;
}
BENCHMARK(BM_PaperClassicalCampaign)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace conelab::rig
