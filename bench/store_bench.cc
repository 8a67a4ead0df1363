// The rig server's storage paths: trace ingest (a run's platform and tilt traces, compressed and
// inserted in one transaction) and the results query with 10,000 campaigns stored.
#include <filesystem>
#include <random>

#include <benchmark/benchmark.h>

#include "storage/campaign_store.h"

namespace conelab::storage {
namespace {

std::string TempDb(const char* name) {
  const std::string path = (std::filesystem::temp_directory_path() / name).string();
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
  return path;
}

v1::Campaign MakeCampaign(int i) {
  v1::Campaign c;
  c.set_campaign_id("cmp-bench-" + std::to_string(i));
  c.set_rig_id("rig-bench");
  c.set_name("bench " + std::to_string(i));
  c.set_state(v1::CAMPAIGN_STATE_FINISHED);
  c.set_submitted_unix_s(1.7e9 + i);
  c.set_runs_total(4);
  c.set_pacing(v1::PACING_FAST);
  v1::TestPoint* p = c.mutable_spec()->add_points();
  p->set_motion(v1::MOTION_CLASSICAL);
  p->set_freq_hz(1.0);
  p->set_cone_angle_deg(5);
  return c;
}

RunRecord MakeRun(const std::string& campaign_id, int point, int samples) {
  RunRecord run;
  run.campaign_id = campaign_id;
  run.point.set_point_index(point);
  run.point.set_motion("classical");
  run.point.set_freq_hz(1.0 + point);
  run.point.set_freq_x_hz(1.0 + point);
  run.point.set_freq_y_hz(1.0 + point);
  run.point.set_cone_angle_deg(5.0);
  for (const char* axis : {"roll", "pitch"}) {
    v1::AxisResult a;
    a.set_axis(axis);
    a.set_sensitivity_db(-0.1);
    run.axes.push_back(a);
  }
  TraceData platform{"platform", std::vector<std::string>(21, "c"), {}};
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-6);
  for (int k = 0; k < samples; ++k) {
    for (int c = 0; c < 21; ++c) platform.row_major.push_back(0.6 + 0.01 * std::sin(k * 0.01 + c) + noise(rng));
  }
  run.traces.push_back(std::move(platform));
  return run;
}

void BM_TraceIngest(benchmark::State& state) {
  const std::string path = TempDb("conelab_bench_ingest.db");
  auto store = *CampaignStore::Open(path);
  (void)store->InsertCampaign(MakeCampaign(0));
  const int samples = 10000;  // a 10 s run at 1 kHz
  int point = 0;
  for (auto _ : state) {
    state.PauseTiming();
    RunRecord run = MakeRun("cmp-bench-0", point++, samples);
    state.ResumeTiming();
    if (!store->InsertRun(run).ok()) state.SkipWithError("insert failed");
  }
  state.counters["samples_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * samples, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TraceIngest)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ResultsWithTenThousandCampaigns(benchmark::State& state) {
  static std::unique_ptr<CampaignStore> store = [] {
    auto s = *CampaignStore::Open(TempDb("conelab_bench_10k.db"));
    for (int i = 0; i < 10000; ++i) {
      (void)s->InsertCampaign(MakeCampaign(i));
      if (i % 100 == 0) {
        for (int p = 0; p < 4; ++p) (void)s->InsertRun(MakeRun("cmp-bench-" + std::to_string(i), p, 10));
      }
    }
    return s;
  }();
  int i = 0;
  for (auto _ : state) {
    const auto r = store->Results("cmp-bench-" + std::to_string((i++ % 100) * 100));
    benchmark::DoNotOptimize(r.ok());
  }
}
BENCHMARK(BM_ResultsWithTenThousandCampaigns)->Unit(benchmark::kMicrosecond)->UseRealTime();

void BM_ListPageWithTenThousandCampaigns(benchmark::State& state) {
  auto store = *CampaignStore::Open(TempDb("conelab_bench_list.db"));
  for (int i = 0; i < 10000; ++i) (void)store->InsertCampaign(MakeCampaign(i));
  CampaignQuery request;
  request.page_size = 50;
  request.states.push_back(v1::CAMPAIGN_STATE_FINISHED);
  for (auto _ : state) benchmark::DoNotOptimize(store->ListCampaigns(request).ok());
}
BENCHMARK(BM_ListPageWithTenThousandCampaigns)->Unit(benchmark::kMicrosecond)->UseRealTime();

}  // namespace
}  // namespace conelab::storage
