// Allocation failures inside SQLite, as SQLite's own malloc tests inject them: every allocation of
// a store's workload fails in turn (once, then from that point on). The store must answer each
// call with a status — never crash or hang — and afterwards work again with the file intact and
// every stored run whole.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <unistd.h>

#include "storage/campaign_store.h"
#include "storage/sqlite.h"
#include "store_fixtures.h"

namespace conelab::storage {
namespace {

namespace fs = std::filesystem;

sqlite3_mem_methods g_default;
std::atomic<int64_t> g_countdown{-1};  // allocations until the failure; -1 = never
std::atomic<bool> g_persistent{false};  // keep failing once it started
std::atomic<int64_t> g_failures{0};

bool ShouldFail() {
  int64_t left = g_countdown.load();
  while (left > 0) {
    if (g_countdown.compare_exchange_weak(left, left - 1)) {
      if (left - 1 > 0) return false;
      if (!g_persistent.load()) g_countdown.store(-1);
      ++g_failures;
      return true;
    }
  }
  if (left == 0) {  // persistent
    ++g_failures;
    return true;
  }
  return false;
}
void* Malloc(int n) { return ShouldFail() ? nullptr : g_default.xMalloc(n); }
void* Realloc(void* p, int n) { return ShouldFail() ? nullptr : g_default.xRealloc(p, n); }

// Installed before main(): SQLite takes its allocator only before it is initialized.
const bool g_installed = [] {
  if (sqlite3_config(SQLITE_CONFIG_GETMALLOC, &g_default) != SQLITE_OK) return false;
  sqlite3_mem_methods m = g_default;
  m.xMalloc = Malloc;
  m.xRealloc = Realloc;
  return sqlite3_config(SQLITE_CONFIG_MALLOC, &m) == SQLITE_OK;
}();

void Arm(int64_t nth, bool persistent) {
  g_persistent.store(persistent);
  g_countdown.store(nth);
}
void Disarm() { g_countdown.store(-1); }

// A slice of what the server does: a run, a state transition, statistics, reads.
void Workload(CampaignStore* store, int replicate) {
  (void)store->InsertRun(testing::SineRun(replicate, 5000));
  (void)store->UpdateCampaign(testing::RunningCampaign(100, replicate + 1));
  v1::AxisStatistics stats;
  stats.set_axis("roll");
  (void)store->InsertStatistics("cmp-1", 0, {stats});
  (void)store->GetCampaign("cmp-1");
  (void)store->Results("cmp-1");
  (void)store->ListCampaigns(CampaignQuery{});
}

TEST(MallocFailure, EveryFailingAllocationIsAnErrorNeverACrash) {
  ASSERT_TRUE(g_installed) << "SQLite was initialized before the allocator could be installed";
  const fs::path dir = fs::temp_directory_path() / ("conelab-nomem-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "rig.db").string();
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(path);
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->InsertCampaign(testing::RunningCampaign(100, 0)).ok());
  int replicate = 0;
  // How many allocations the workload makes, so that every one of them fails in turn.
  constexpr int64_t kMany = int64_t{1} << 40;
  Arm(kMany, false);
  Workload(store->get(), replicate++);
  const int64_t allocations = kMany - g_countdown.load();
  Disarm();
  ASSERT_GT(allocations, 50);
  RecordProperty("allocations_per_workload", static_cast<int>(allocations));
  int64_t injected = 0;
  // GIVEN the k-th allocation of the workload failing, once (every k) and then for good (every
  // 5th k)
  for (const bool persistent : {false, true}) {
    for (int64_t k = 1; k <= allocations; k += persistent ? 5 : 1) {
      Arm(k, persistent);
      // WHEN the store works through it
      Workload(store->get(), replicate++);
      Disarm();
      // THEN it still works: a fresh run goes in whole
      const Status after = (*store)->InsertRun(testing::SineRun(replicate++, 5000));
      ASSERT_TRUE(after.ok()) << "k = " << k << (persistent ? " (persistent): " : ": ")
                              << after.ToString();
    }
    injected = g_failures.load();
  }
  EXPECT_GE(injected, allocations);
  // ... and the file is intact, every run with its results and every trace chunk
  store->reset();
  StatusOr<std::unique_ptr<Database>> db = Database::Open(path);
  ASSERT_TRUE(db.ok());
  StatusOr<Statement> check = (*db)->Prepare("PRAGMA integrity_check");
  ASSERT_TRUE(check.ok() && *check->Step());
  EXPECT_EQ(check->ColumnText(0), "ok");
  StatusOr<Statement> orphans = (*db)->Prepare(
      "SELECT COUNT(*) FROM runs r WHERE (SELECT COUNT(*) FROM axis_results a WHERE "
      "a.campaign_id = r.campaign_id AND a.replicate = r.replicate) != 1 OR (SELECT COUNT(*) "
      "FROM trace_chunks t WHERE t.campaign_id = r.campaign_id AND t.replicate = r.replicate) != 2");
  ASSERT_TRUE(orphans.ok() && *orphans->Step());
  EXPECT_EQ(orphans->ColumnInt(0), 0);
  db->reset();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace conelab::storage
