// Power loss under the campaign store, SQLite-style: a VFS keeps what was not synced and a power
// cut at a seeded moment — inside any write of a workload of state transitions, runs with traces
// and replicate statistics — drops those writes or tears them. After every cut the database must
// be intact, every write acknowledged as durable (synchronous=FULL: campaigns, runs) must be
// there, and every run that is there must be whole. Statistics commit with NORMAL and may be lost
// (they are recomputed from the runs): that is the choice this test exercises.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <set>
#include <unistd.h>

#include "power_loss_vfs.h"
#include "store_fixtures.h"
#include "storage/campaign_store.h"
#include "storage/sqlite.h"

namespace conelab::storage {
namespace {

namespace fs = std::filesystem;
using testing::PowerLossMode;

constexpr int kRuns = 8;
constexpr int kChunksPerRun = 2;

// What the workload was told had succeeded before the power went (acknowledged and not crashed).
struct Acknowledged {
  bool campaign = false;
  std::set<int> runs;
  int runs_done = 0;
};

// Runs the workload; the armed crash strikes somewhere inside it.
Acknowledged RunWorkload(CampaignStore* store) {
  Acknowledged ack;
  auto durable = [](const Status& s) { return s.ok() && !testing::Crashed(); };
  ack.campaign = durable(store->InsertCampaign(testing::RunningCampaign(kRuns, 0)));
  for (int r = 0; r < kRuns; ++r) {
    if (durable(store->InsertRun(testing::SineRun(r, kChunksPerRun * kTraceChunkSamples)))) ack.runs.insert(r);
    v1::AxisStatistics stats;
    stats.set_axis("roll");
    stats.set_replicates(r + 1);
    (void)store->InsertStatistics("cmp-1", 0, {stats});  // NORMAL: may be lost
    if (durable(store->UpdateCampaign(testing::RunningCampaign(kRuns, r + 1)))) ack.runs_done = r + 1;
  }
  return ack;
}

int64_t Scalar(Database* db, const std::string& sql) {
  StatusOr<Statement> s = db->Prepare(sql);
  EXPECT_TRUE(s.ok()) << sql;
  if (!s.ok()) return -1;
  StatusOr<bool> row = s->Step();
  EXPECT_TRUE(row.ok() && *row) << sql;
  return s->ColumnInt(0);
}

class PowerLossTest : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_TRUE(testing::RegisterPowerLossVfs().ok()); }
  fs::path Dir(int seed) const {
    return fs::temp_directory_path() /
           ("conelab-power-" + std::to_string(::getpid()) + "-" + std::to_string(seed));
  }
};

TEST_F(PowerLossTest, AcknowledgedWritesSurviveAndTheDatabaseStaysIntact) {
  // How many writes the workload makes, to spread the cuts over all of them.
  int64_t writes = 0;
  {
    const fs::path dir = Dir(0);
    fs::remove_all(dir);
    fs::create_directories(dir);
    testing::ResetPowerLoss();
    StatusOr<std::unique_ptr<CampaignStore>> store =
        CampaignStore::Open((dir / "rig.db").string(), testing::kPowerLossVfsName);
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    testing::ArmCrash(int64_t{1} << 40);
    (void)RunWorkload(store->get());
    writes = (int64_t{1} << 40) - testing::WritesLeft();
    store->reset();
    testing::ResetPowerLoss();
    fs::remove_all(dir);
  }
  ASSERT_GT(writes, 20);

  std::mt19937_64 rng(20261215);
  int cuts = 0, runs_checked = 0, torn = 0;
  for (int seed = 1; seed <= 48; ++seed) {
    // GIVEN a fresh store whose machine loses power inside a seeded write of the workload
    const fs::path dir = Dir(seed);
    fs::remove_all(dir);
    fs::create_directories(dir);
    const std::string path = (dir / "rig.db").string();
    testing::ResetPowerLoss();
    Acknowledged ack;
    {
      StatusOr<std::unique_ptr<CampaignStore>> store =
          CampaignStore::Open(path, testing::kPowerLossVfsName);
      ASSERT_TRUE(store.ok()) << store.status().ToString();
      testing::ArmCrash(1 + static_cast<int64_t>(rng() % static_cast<uint64_t>(writes)));
      ack = RunWorkload(store->get());
      ASSERT_TRUE(testing::Crashed()) << seed;
    }  // the dead machine's store goes away; nothing it writes now lands
    // WHEN the power comes back (unsynced writes lost, or a prefix of them with one torn)
    const PowerLossMode mode = seed % 2 == 0 ? PowerLossMode::kTornPrefix : PowerLossMode::kDropUnsynced;
    torn += mode == PowerLossMode::kTornPrefix;
    testing::PowerLoss(mode, static_cast<uint64_t>(seed));
    ++cuts;
    // THEN the store opens on the plain VFS, the file is intact, and what was acknowledged is
    // there, each run whole
    StatusOr<std::unique_ptr<CampaignStore>> reopened = CampaignStore::Open(path);
    ASSERT_TRUE(reopened.ok()) << "seed " << seed << ": " << reopened.status().ToString();
    StatusOr<std::unique_ptr<Database>> db = Database::Open(path);
    ASSERT_TRUE(db.ok());
    {
      StatusOr<Statement> check = (*db)->Prepare("PRAGMA integrity_check");
      ASSERT_TRUE(check.ok());
      ASSERT_TRUE(*check->Step());
      EXPECT_EQ(check->ColumnText(0), "ok") << "seed " << seed;
    }
    EXPECT_EQ(Scalar(db->get(), "SELECT COUNT(*) FROM pragma_foreign_key_check"), 0) << seed;
    if (ack.campaign) {
      StatusOr<v1::Campaign> c = (*reopened)->GetCampaign("cmp-1");
      ASSERT_TRUE(c.ok()) << "seed " << seed << ": acknowledged campaign lost";
      EXPECT_GE(c->runs_done(), ack.runs_done) << seed;
    }
    StatusOr<std::set<std::pair<int, int>>> present = (*reopened)->FinishedRuns("cmp-1");
    ASSERT_TRUE(present.ok());
    for (const int r : ack.runs) EXPECT_TRUE(present->count({0, r})) << "seed " << seed << " run " << r;
    for (const auto& [point, r] : *present) {
      ++runs_checked;
      const std::string where = " WHERE campaign_id = 'cmp-1' AND point_index = 0 AND replicate = " +
                                std::to_string(r);
      EXPECT_EQ(Scalar(db->get(), "SELECT COUNT(*) FROM axis_results" + where), 1) << seed;
      EXPECT_EQ(Scalar(db->get(), "SELECT COUNT(*) FROM trace_chunks" + where), kChunksPerRun) << seed;
    }
    reopened->reset();
    db->reset();
    fs::remove_all(dir);
  }
  EXPECT_EQ(cuts, 48);
  EXPECT_GT(runs_checked, 0);
  EXPECT_EQ(torn, 24);
  RecordProperty("writes_per_workload", static_cast<int>(writes));
  RecordProperty("runs_checked", runs_checked);
}

}  // namespace
}  // namespace conelab::storage
