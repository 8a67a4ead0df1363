// The campaign runner over a rig backend: what the server and `conelab sweep` share. Runs go
// through the real twin; a decorator around it records what the runner asked for.
#include "rig/campaign.h"

#include <mutex>
#include <stdexcept>

#include <gtest/gtest.h>

#include "core/math/units.h"
#include "rig/twin/twin_rig.h"

namespace conelab::rig {
namespace {

Campaign SmallCampaign(int points, int replicates) {
  Campaign c;
  c.replicates = replicates;
  for (int i = 0; i < points; ++i) {
    PlannedPoint p;
    p.point.motion = ClassicalCone{DegToRad(2.0), 2.0 + i};
    p.point.periods = 2;
    p.point.settle_s = 0.0;
    p.device = {"ideal", *ParseDeviceProfile("ideal")};
    p.seed = 100 + static_cast<uint64_t>(i);
    c.points.push_back(p);
  }
  return c;
}

// The twin, with a record of the seeds it ran and an optional failure on one run.
class RecordingRig final : public Rig {
 public:
  const RigCapabilities& Capabilities() const override { return twin_.Capabilities(); }
  StatusOr<PointResult> RunPoint(const PlannedPoint& p, const PointObserver& o,
                                 const StopToken& stop) override {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      seeds_.push_back(p.seed);
      if (throw_on_seed_ == p.seed) throw std::runtime_error("boom");
      if (fail_on_seed_ == p.seed) return Status(StatusCode::kAborted, "leg 1 tracking error");
    }
    return twin_.RunPoint(p, o, stop);
  }
  std::vector<uint64_t> seeds() {
    std::lock_guard<std::mutex> lock(mutex_);
    return seeds_;
  }
  uint64_t fail_on_seed_ = 0, throw_on_seed_ = 0;

 private:
  TwinRig twin_{{}};
  std::mutex mutex_;
  std::vector<uint64_t> seeds_;
};

class Collector final : public RunSink {
 public:
  PointObserver Starting(int i, int r, const PlannedPoint&) override {
    started.push_back({i, r});
    PointObserver o;
    o.on_cycle = [this](const CycleSample&) { ++cycles; };
    return o;
  }
  Status Finished(const PlannedPoint& run, const PointResult&, const CampaignProgress& p) override {
    progress.push_back(p);
    seeds.push_back(run.seed);
    if (fail_after > 0 && static_cast<int>(progress.size()) == fail_after) {
      return Status(StatusCode::kUnavailable, "storing failed: disk full");
    }
    return Status::Ok();
  }
  void Failed(int i, int r, const Status& error) override { failed.push_back({i, r, error}); }

  struct Failure {
    int point, replicate;
    Status error;
  };
  std::vector<std::pair<int, int>> started;
  std::vector<CampaignProgress> progress;
  std::vector<uint64_t> seeds;
  std::vector<Failure> failed;
  long cycles = 0;
  int fail_after = 0;
};

TEST(CampaignRunner, ResumingSkipsTheDoneRunsAndGivesTheSameNumbersForTheRest) {
  const Campaign c = SmallCampaign(2, 3);
  RecordingRig rig;
  const StatusOr<CampaignResult> whole = RunCampaign(rig, c, RunOptions{}, nullptr);
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();

  RecordingRig resumed_rig;
  RunOptions resume;
  resume.skip = {{0, 0}, {0, 1}, {1, 2}};
  Collector sink;
  const StatusOr<CampaignResult> rest = RunCampaign(resumed_rig, c, resume, &sink);
  ASSERT_TRUE(rest.ok()) << rest.status().ToString();
  EXPECT_EQ(resumed_rig.seeds().size(), 3u);
  ASSERT_EQ(sink.started, (std::vector<std::pair<int, int>>{{0, 2}, {1, 0}, {1, 1}}));
  // Progress counts the skipped runs as done; a point is complete with its last replicate.
  ASSERT_EQ(sink.progress.size(), 3u);
  EXPECT_EQ(sink.progress[0].runs_done, 4);
  EXPECT_EQ(sink.progress[2].runs_done, 6);
  EXPECT_EQ(sink.progress[0].runs_total, 6);
  EXPECT_TRUE(sink.progress[0].point_complete);   // point 0: replicate 2 was its last
  EXPECT_FALSE(sink.progress[1].point_complete);  // point 1: replicate 1 still to come
  EXPECT_TRUE(sink.progress[2].point_complete);
  EXPECT_GT(sink.cycles, 0);
  // Each run's seed derives from its point's seed and replicate only.
  EXPECT_EQ(sink.seeds[0], ReplicateSeed(100, 2));
  EXPECT_EQ(sink.seeds[1], ReplicateSeed(101, 0));
  EXPECT_EQ(rest->results[1][0].roll->sensitivity_db, whole->results[1][0].roll->sensitivity_db);
  EXPECT_EQ(rest->results[0][2].roll->sensor_amplitude_rad,
            whole->results[0][2].roll->sensor_amplitude_rad);
}

TEST(CampaignRunner, AFailedRunStopsTheCampaignNamingIt) {
  const Campaign c = SmallCampaign(2, 2);
  RecordingRig rig;
  rig.fail_on_seed_ = ReplicateSeed(101, 0);
  Collector sink;
  const StatusOr<CampaignResult> r = RunCampaign(rig, c, RunOptions{}, &sink);
  EXPECT_EQ(r.status().code(), StatusCode::kAborted);
  EXPECT_EQ(r.status().message(), "point 1, replicate 0: leg 1 tracking error");
  ASSERT_EQ(sink.failed.size(), 1u);
  EXPECT_EQ(sink.failed[0].point, 1);
  EXPECT_EQ(sink.progress.size(), 2u);  // point 0's runs, not point 1's second
}

TEST(CampaignRunner, TheSinksErrorIsReturnedUnchanged) {
  const Campaign c = SmallCampaign(1, 3);
  RecordingRig rig;
  Collector sink;
  sink.fail_after = 2;
  const StatusOr<CampaignResult> r = RunCampaign(rig, c, RunOptions{}, &sink);
  EXPECT_EQ(r.status().code(), StatusCode::kUnavailable);
  EXPECT_EQ(r.status().message(), "storing failed: disk full");
  EXPECT_EQ(rig.seeds().size(), 2u);  // the third run never started
}

TEST(CampaignRunner, AStopRequestedBeforeTheStartRunsNothing) {
  const Campaign c = SmallCampaign(1, 2);
  RecordingRig rig;
  std::atomic<bool> stop{true};
  RunOptions options;
  options.stop = StopToken(&stop);
  const StatusOr<CampaignResult> r = RunCampaign(rig, c, options, nullptr);
  EXPECT_EQ(r.status().code(), StatusCode::kCancelled);
  EXPECT_TRUE(rig.seeds().empty());
}

TEST(CampaignRunner, AnExceptionOnAPoolThreadReachesTheCaller) {
  const Campaign c = SmallCampaign(2, 2);
  RecordingRig rig;
  rig.throw_on_seed_ = ReplicateSeed(101, 1);  // the last run: on whichever thread takes it
  RunOptions options;
  options.jobs = 2;
  EXPECT_THROW((void)RunCampaign(rig, c, options, nullptr), std::runtime_error);
}

}  // namespace
}  // namespace conelab::rig
