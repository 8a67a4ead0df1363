#include "rig/campaign.h"

#include <mutex>
#include <thread>

#include "core/analysis/statistics.h"
#include "core/math/random.h"

namespace conelab::rig {

uint64_t ReplicateSeed(uint64_t point_seed, int replicate) {
  return Rng::Derive(point_seed, static_cast<uint64_t>(replicate));
}

StatusOr<CampaignResult> RunCampaign(const Campaign& campaign, int jobs,
                                     const std::function<void(const CampaignProgress&)>& progress,
                                     const std::atomic<bool>* cancel) {
  const int points = static_cast<int>(campaign.points.size());
  const int total = points * campaign.replicates;
  CampaignResult out;
  out.results.assign(static_cast<size_t>(points),
                     std::vector<PointResult>(static_cast<size_t>(campaign.replicates)));
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::mutex mutex;  // guards first_error, done and the progress callback
  Status first_error;
  int first_error_run = total;
  int done = 0;

  auto worker = [&] {
    while (!failed.load()) {
      if (cancel != nullptr && cancel->load()) return;
      const int run = next.fetch_add(1);
      if (run >= total) return;
      const int i = run / campaign.replicates, r = run % campaign.replicates;
      SimulatedPoint spec = campaign.points[static_cast<size_t>(i)];
      spec.seed = ReplicateSeed(spec.seed, r);
      StatusOr<PointResult> result = RunSimulatedPoint(spec);
      std::lock_guard<std::mutex> lock(mutex);
      if (!result.ok()) {
        // Keep the error of the earliest run so the message does not depend on scheduling.
        if (run < first_error_run) {
          first_error_run = run;
          first_error = result.status().WithPrefix("point " + std::to_string(i) + ", replicate " +
                                                   std::to_string(r));
        }
        failed.store(true);
        return;
      }
      out.results[static_cast<size_t>(i)][static_cast<size_t>(r)] = *std::move(result);
      ++done;
      if (progress) progress({done, total, i, r});
    }
  };
  const int threads = std::max(1, std::min(jobs, total));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failed.load()) return first_error;
  if (cancel != nullptr && cancel->load() && done < total) {
    return Status(StatusCode::kCancelled, "campaign cancelled");
  }
  for (const auto& point : out.results) {
    for (const PointResult& r : point) out.simulated_s += r.simulated_s;
  }
  return out;
}

AxisStatistics Summarize(const std::vector<AxisResult>& replicates) {
  AxisStatistics s;
  s.replicates = static_cast<int>(replicates.size());
  auto field = [&](double AxisResult::*member, double* mean, double* std) {
    std::vector<double> values;
    values.reserve(replicates.size());
    for (const AxisResult& r : replicates) values.push_back(r.*member);
    *mean = Mean(values);
    *std = SampleStd(values);
  };
  for (double AxisResult::*member :
       {&AxisResult::frequency_hz, &AxisResult::command_amplitude_rad,
        &AxisResult::platform_amplitude_rad, &AxisResult::sensor_amplitude_rad,
        &AxisResult::sensitivity_db, &AxisResult::phase_rad, &AxisResult::platform_drift_rad_s,
        &AxisResult::sensor_drift_rad_s, &AxisResult::relative_drift_pct_s,
        &AxisResult::residual_rms_rad, &AxisResult::tracking_gain,
        &AxisResult::tracking_phase_rad}) {
    field(member, &(s.mean.*member), &(s.std.*member));
  }
  return s;
}

}  // namespace conelab::rig
