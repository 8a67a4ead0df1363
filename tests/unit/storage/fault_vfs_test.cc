#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "storage/campaign_store.h"
#include "storage/fault_vfs.h"

namespace conelab::storage {
namespace {

namespace fs = std::filesystem;

struct Paths {
  Paths() {
    dir = fs::temp_directory_path() / ("conelab-vfs-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Paths() { fs::remove_all(dir); }
  std::string db() const { return (dir / "rig.db").string(); }
  std::string trigger() const { return (dir / "fault").string(); }
  void Inject(const char* kind) const { std::ofstream(trigger()) << kind << "\n"; }
  void Clear() const { fs::remove(trigger()); }
  fs::path dir;
};

v1::Campaign Campaign(const std::string& id) {
  v1::Campaign c;
  c.set_campaign_id(id);
  c.set_rig_id("rig");
  c.set_state(v1::CAMPAIGN_STATE_RUNNING);
  c.set_runs_total(1);
  c.set_pacing(v1::PACING_FAST);
  return c;
}

RunRecord MakeRun(const std::string& id, int samples) {
  RunRecord run;
  run.campaign_id = id;
  run.point.set_motion("classical");
  v1::AxisResult a;
  a.set_axis("roll");
  run.axes.push_back(a);
  TraceData t{"platform", {"t_s", "x"}, {}};
  for (int k = 0; k < samples; ++k) t.row_major.insert(t.row_major.end(), {k * 1e-3, std::sin(k * 0.37)});
  run.traces.push_back(t);
  return run;
}

class FaultVfsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(RegisterFaultVfs(paths_.trigger()).ok());
    StatusOr<std::unique_ptr<CampaignStore>> s = CampaignStore::Open(paths_.db(), kFaultVfsName);
    ASSERT_TRUE(s.ok()) << s.status().ToString();
    store_ = *std::move(s);
    ASSERT_TRUE(store_->InsertCampaign(Campaign("cmp-1")).ok());
  }
  Paths paths_;
  std::unique_ptr<CampaignStore> store_;
};

TEST_F(FaultVfsTest, DiskFullRefusesTheRunWholeAndRecovers) {
  // GIVEN a full disk
  paths_.Inject("full");
  // WHEN a run with a large trace is stored
  const Status s = store_->InsertRun(MakeRun("cmp-1", 200000));
  // THEN it is refused as RESOURCE_EXHAUSTED, nothing of it is there, and reads still work
  EXPECT_EQ(s.code(), StatusCode::kResourceExhausted) << s.ToString();
  EXPECT_TRUE(store_->FinishedRuns("cmp-1")->empty());
  EXPECT_EQ(store_->GetCampaign("cmp-1")->state(), v1::CAMPAIGN_STATE_RUNNING);
  // AND once space is back the same write succeeds
  paths_.Clear();
  EXPECT_TRUE(store_->Ping().ok());
  EXPECT_TRUE(store_->InsertRun(MakeRun("cmp-1", 200000)).ok());
  EXPECT_EQ(store_->FinishedRuns("cmp-1")->size(), 1u);
}

TEST_F(FaultVfsTest, IoErrorRefusesEveryWrite) {
  paths_.Inject("ioerr");
  v1::Campaign c = Campaign("cmp-1");
  c.set_state(v1::CAMPAIGN_STATE_FAILED);
  const Status s = store_->UpdateCampaign(c);
  EXPECT_EQ(s.code(), StatusCode::kUnavailable) << s.ToString();
  EXPECT_NE(s.message().find("I/O"), std::string::npos) << s.message();
  paths_.Clear();
  EXPECT_TRUE(store_->UpdateCampaign(c).ok());
  EXPECT_EQ(store_->GetCampaign("cmp-1")->state(), v1::CAMPAIGN_STATE_FAILED);
}

}  // namespace
}  // namespace conelab::storage
