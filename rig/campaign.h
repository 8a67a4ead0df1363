// A campaign on the digital twin: every test point times its replicates, run on `jobs` threads.
// Each (point, replicate) runs on a fresh twin seeded from the point's seed and the replicate
// index, so the results are identical whatever the number of threads. Results keep their order.
//
// Thread safety: RunCampaign is reentrant; the progress callback is called from worker threads,
// serialised by the executor.
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "rig/simulation.h"

namespace conelab::rig {

// The rig's own bounds (rig configuration: RigConfig.safety, the servo rate). A campaign may only
// tighten them; planning refuses what they do not allow, naming the bound.
struct RigBounds {
  double servo_rate_hz = 1000.0;
  double max_tracking_error_m = 0.03;     // the following-error watchdog's bound
  double stroke_margin_m = 0.002;         // measured legs beyond the stroke by more: a fault
  double max_point_duration_s = 3600.0;   // one test point, ramps included
  double max_campaign_motion_s = 86400.0; // all points times their replicates
};

struct Campaign {
  std::string name;
  std::vector<SimulatedPoint> points;  // seeds set per point
  int replicates = 1;
  double motion_s = 0.0;  // every point's duration times the replicates
};

struct CampaignProgress {
  int runs_done = 0;
  int runs_total = 0;
  int point_index = -1;  // of the run that just finished
  int replicate = -1;
};

struct CampaignResult {
  // results[i][r]: point i, replicate r.
  std::vector<std::vector<PointResult>> results;
  double simulated_s = 0.0;
};

// The seed of replicate r of a point whose seed is `point_seed`.
uint64_t ReplicateSeed(uint64_t point_seed, int replicate);

// Runs every point; stops at the first failure and returns it (naming the point). `cancel`, when
// given, is polled between runs.
StatusOr<CampaignResult> RunCampaign(const Campaign& campaign, int jobs,
                                     const std::function<void(const CampaignProgress&)>& progress,
                                     const std::atomic<bool>* cancel = nullptr);

// Mean and sample standard deviation of each quantity over the replicates of one axis.
struct AxisStatistics {
  AxisResult mean;
  AxisResult std;
  int replicates = 0;
};
AxisStatistics Summarize(const std::vector<AxisResult>& replicates);

}  // namespace conelab::rig
