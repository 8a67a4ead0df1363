// The campaign store on a real SQLite file: the schema-2 migration over a schema-1 database with
// data in it, request ids per submitter, strict page tokens and byte-bounded pages, trace chunks
// streamed during a run and taken into it, the crash count and the durable rig state.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <unistd.h>

#include "storage/campaign_store.h"
#include "storage/sqlite.h"

namespace conelab::storage {
namespace {

namespace fs = std::filesystem;

struct TempDb {
  TempDb() {
    dir = fs::temp_directory_path() / ("conelab-store-" + std::to_string(::getpid()) + "-" +
                                       std::to_string(counter++));
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDb() { fs::remove_all(dir); }
  std::string path() const { return (dir / "rig.db").string(); }
  fs::path dir;
  static inline int counter = 0;
};

v1::Campaign MakeCampaign(const std::string& id, const std::string& submitter,
                          const std::string& request_id, const std::string& name = "c") {
  v1::Campaign c;
  c.set_campaign_id(id);
  c.set_rig_id("rig");
  c.set_request_id(request_id);
  c.set_name(name);
  c.set_submitter(submitter);
  c.set_state(v1::CAMPAIGN_STATE_QUEUED);
  c.set_runs_total(1);
  c.set_pacing(v1::PACING_FAST);
  c.mutable_spec()->set_name(name);
  return c;
}

int64_t Count(Database* db, const std::string& sql) {
  StatusOr<Statement> s = db->Prepare(sql);
  EXPECT_TRUE(s.ok());
  EXPECT_TRUE(s->Step().ok());
  return s->ColumnInt(0);
}

TEST(CampaignStore, MigratesASchemaOneDatabaseKeepingItsData) {
  // GIVEN a schema-1 database with a campaign, a point, a run, its results and a trace chunk
  TempDb t;
  {
    StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Migrate(db->get(), 1).ok());
    ASSERT_TRUE((*db)->Execute(R"sql(
      INSERT INTO campaigns (campaign_id, rig_id, request_id, name, state, pacing, submitter,
        submitted_unix_s, runs_total, spec, spec_json)
      VALUES ('cmp-1', 'rig', 'r1', 'old', 'CAMPAIGN_STATE_FINISHED', 'PACING_FAST', 'alice', 1, 1,
              x'', '{}');
      INSERT INTO points VALUES ('cmp-1', 0, 'classical', 1, 0, 0, 5);
      INSERT INTO runs VALUES ('cmp-1', 0, 0, 7, 12.5, 2);
      INSERT INTO axis_results VALUES ('cmp-1', 0, 0, 'roll', 1, 5, 5, -0.01, -30, 0.01, 0.001,
                                       5, 1, 0, 0, 0);
      INSERT INTO trace_chunks VALUES ('cmp-1', 0, 0, 'platform', 0, 't_s', 0, x'');
    )sql").ok());
  }
  // WHEN the store opens it
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  // THEN every row is there, the view still joins them, the foreign keys hold, and request ids
  // are per submitter
  StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(Count(db->get(), "SELECT value FROM meta WHERE key = 'schema_version'"),
            kSchemaVersion);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_results WHERE campaign_id = 'cmp-1'"), 1);
  // The run stored before uncertainties were: NULL in the view, 0 through the API.
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_results WHERE sensitivity_u_db IS NULL "
                             "AND phase_u_deg IS NULL AND relative_drift_u_pct_s IS NULL"),
            1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM trace_chunks"), 1);
  EXPECT_EQ(Count(db->get(), "SELECT crashes FROM campaigns WHERE campaign_id = 'cmp-1'"), 0);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM pragma_foreign_key_check"), 0);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM pragma_foreign_keys"), 1);
  StatusOr<v1::Campaign> old = (*store)->GetCampaign("cmp-1");
  ASSERT_TRUE(old.ok());
  EXPECT_EQ(old->submitter(), "alice");
  EXPECT_EQ(old->request_id(), "r1");
  StatusOr<v1::CampaignResults> results = (*store)->Results("cmp-1");
  ASSERT_TRUE(results.ok()) << results.status().ToString();
  ASSERT_EQ(results->points_size(), 1);
  ASSERT_EQ(results->points(0).runs_size(), 1);
  EXPECT_EQ(results->points(0).runs(0).sensitivity_u_db(), 0.0);
  EXPECT_EQ(results->points(0).runs(0).uncertainty().phase_deg().combined(), 0.0);
  EXPECT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-2", "bob", "r1")).ok());
  EXPECT_EQ((*store)->InsertCampaign(MakeCampaign("cmp-3", "alice", "r1")).code(),
            StatusCode::kAlreadyExists);
  // Deleting the campaign still cascades to its rows (the rebuilt table is the parent).
  ASSERT_TRUE((*db)->Execute("DELETE FROM campaigns WHERE campaign_id = 'cmp-1'").ok());
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM runs"), 0);
}

TEST(CampaignStore, SchemaSixFillsTheStatisticsColumnsOfOlderRowsAndItsViewsReadThem) {
  // GIVEN a schema-5 database whose statistics are only a blob (and a campaign without a serial)
  TempDb t;
  v1::AxisStatistics roll;
  roll.set_axis("roll");
  roll.set_replicates(5);
  roll.set_freq_hz(4.0);
  roll.set_sensitivity_db(-5.949);
  roll.set_sensitivity_db_std(3.39e-4);
  roll.set_sensitivity_u_db(1.5e-4);
  roll.set_phase_deg(-114.9);
  roll.set_phase_u_deg(0.588);
  roll.set_relative_drift_pct_s(-0.013);
  roll.set_relative_drift_u_pct_s(0.0153);
  roll.set_tilt_offset_deg(0.012);
  roll.set_tilt_offset_u_deg(0.004);
  roll.mutable_uncertainty()->mutable_sensitivity_db()->set_expanded(4.3e-4);
  roll.mutable_uncertainty()->mutable_sensitivity_db()->set_coverage_factor(2.87);
  roll.mutable_uncertainty()->mutable_relative_drift_pct_s()->set_expanded(0.044);
  {
    StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Migrate(db->get(), 5).ok());
    ASSERT_TRUE((*db)->Execute(R"sql(
      INSERT INTO campaigns (campaign_id, rig_id, request_id, name, state, pacing, submitter,
        submitted_unix_s, finished_unix_s, runs_total, spec, spec_json)
      VALUES ('cmp-1', 'rig', NULL, 'old', 'CAMPAIGN_STATE_FINISHED', 'PACING_FAST', 'alice', 1, 9, 5,
              x'', '{"device": "lowpass:fc=2"}');
      INSERT INTO points (campaign_id, point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg)
        VALUES ('cmp-1', 0, 'classical', 4, 4, 4, 3);
    )sql").ok());
    std::string blob;
    roll.SerializeToString(&blob);
    StatusOr<Statement> insert = (*db)->Prepare("INSERT INTO replicate_stats VALUES ('cmp-1', 0, 'roll', 5, ?, ?, ?)");
    ASSERT_TRUE(insert.ok());
    insert->BindBlob(1, blob.data(), blob.size()).Bind(2, roll.sensitivity_db()).Bind(3, roll.sensitivity_db_std());
    ASSERT_TRUE(insert->Run().ok());
  }
  // WHEN the store opens it, and a new campaign with a serial is stored
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  v1::Campaign fresh = MakeCampaign("cmp-2", "bob", "");
  fresh.set_device_serial("SN-42");
  ASSERT_TRUE((*store)->InsertCampaign(fresh).ok());
  EXPECT_EQ((*store)->GetCampaign("cmp-2")->device_serial(), "SN-42");
  EXPECT_EQ((*store)->GetCampaign("cmp-1")->device_serial(), "");
  // THEN point_summary has the blob's figures exactly, point_figures a row per quantity, and
  // device_trends leaves out the campaign whose serial was never recorded
  StatusOr<std::unique_ptr<Database>> db = Database::OpenReadOnly(t.path());
  ASSERT_TRUE(db.ok()) << db.status().ToString();
  StatusOr<Statement> q = (*db)->Prepare(
      "SELECT sensitivity_db, sensitivity_u_db, sensitivity_expanded_u_db, sensitivity_k, phase_deg, phase_u_deg, "
      "relative_drift_pct_s, relative_drift_expanded_u_pct_s, tilt_offset_deg, axis_freq_hz, device, "
      "device_serial IS NULL FROM point_summary WHERE campaign_id = 'cmp-1'");
  ASSERT_TRUE(q.ok());
  ASSERT_TRUE(*q->Step());
  EXPECT_EQ(q->ColumnDouble(0), roll.sensitivity_db());
  EXPECT_EQ(q->ColumnDouble(1), roll.sensitivity_u_db());
  EXPECT_EQ(q->ColumnDouble(2), 4.3e-4);
  EXPECT_EQ(q->ColumnDouble(3), 2.87);
  EXPECT_EQ(q->ColumnDouble(4), roll.phase_deg());
  EXPECT_EQ(q->ColumnDouble(5), roll.phase_u_deg());
  EXPECT_EQ(q->ColumnDouble(6), roll.relative_drift_pct_s());
  EXPECT_EQ(q->ColumnDouble(7), 0.044);
  EXPECT_EQ(q->ColumnDouble(8), roll.tilt_offset_deg());
  EXPECT_EQ(q->ColumnDouble(9), 4.0);
  EXPECT_EQ(q->ColumnText(10), "lowpass:fc=2");
  EXPECT_EQ(q->ColumnInt(11), 1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_figures WHERE campaign_id = 'cmp-1'"), 4);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_figures WHERE quantity = 'relative_drift' AND "
                             "unit = '%/s' AND value = -0.013 AND u = 0.0153 AND expanded_u = 0.044"),
            1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM device_trends"), 0);
  // A read-only connection writes nothing.
  EXPECT_FALSE((*db)->Execute("DELETE FROM campaigns").ok());
}

TEST(CampaignStore, SchemaSevenGivesLowerCaseStatesAndEveryFigureAsAColumn) {
  // GIVEN a schema-6 database: a finished campaign with a serial, one run whose expanded
  // uncertainties are only in its budget blob, and statistics whose std of the phase and the
  // drift are only in their blob
  TempDb t;
  v1::AxisStatistics roll;
  roll.set_axis("roll");
  roll.set_replicates(3);
  roll.set_freq_hz(2.0);
  roll.set_sensitivity_db(-0.71);
  roll.set_phase_deg(-60.3);
  roll.set_phase_deg_std(0.021);
  roll.set_relative_drift_pct_s(0.004);
  roll.set_relative_drift_pct_s_std(0.017);
  roll.set_platform_amplitude_deg(8.1);
  roll.set_platform_amplitude_deg_std(1e-5);
  roll.set_sensor_amplitude_deg(7.45);
  roll.set_sensor_amplitude_deg_std(2e-5);
  roll.set_tracking_gain(0.9999);
  v1::UncertaintyBudget budget;
  budget.mutable_sensitivity_db()->set_expanded(3.1e-4);
  budget.mutable_sensitivity_db()->set_coverage_factor(2.0);
  budget.mutable_phase_deg()->set_expanded(0.9);
  budget.mutable_phase_deg()->set_coverage_factor(2.1);
  budget.mutable_relative_drift_pct_s()->set_expanded(0.03);
  budget.mutable_relative_drift_pct_s()->set_coverage_factor(2.2);
  budget.mutable_tilt_offset_deg()->set_expanded(0.008);
  budget.mutable_tilt_offset_deg()->set_coverage_factor(2.3);
  {
    StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
    ASSERT_TRUE(db.ok());
    ASSERT_TRUE(Migrate(db->get(), 6).ok());
    ASSERT_TRUE((*db)->Execute(R"sql(
      INSERT INTO campaigns (campaign_id, rig_id, request_id, name, state, pacing, submitter,
        submitted_unix_s, finished_unix_s, runs_total, spec, spec_json, device_serial)
      VALUES ('cmp-1', 'rig', NULL, 'six', 'CAMPAIGN_STATE_FINISHED', 'PACING_FAST', 'alice', 1, 9, 3,
              x'', '{}', 'SN-7');
      INSERT INTO points (campaign_id, point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg)
        VALUES ('cmp-1', 0, 'classical', 2, 2, 2, 8);
      INSERT INTO runs VALUES ('cmp-1', 0, 0, -8687442303356154935, 12.5, 9);
    )sql").ok());
    std::string budget_blob, stats_blob;
    budget.SerializeToString(&budget_blob);
    roll.SerializeToString(&stats_blob);
    StatusOr<Statement> run = (*db)->Prepare(
        "INSERT INTO axis_results VALUES ('cmp-1', 0, 0, 'roll', 2, 8.1, 7.45, -0.71, -60.3, 0.004, 0.01, 8.1, "
        "0.9999, -0.01, 0, 0, 1e-4, 0.4, 0.015, 0.002, 0.004, ?)");
    ASSERT_TRUE(run.ok());
    run->BindBlob(1, budget_blob.data(), budget_blob.size());
    ASSERT_TRUE(run->Run().ok());
    StatusOr<Statement> stats = (*db)->Prepare(
        "INSERT INTO replicate_stats (campaign_id, point_index, axis, replicates, stats, sensitivity_db, "
        "sensitivity_db_std, phase_deg) VALUES ('cmp-1', 0, 'roll', 3, ?, -0.71, 0, -60.3)");
    ASSERT_TRUE(stats.ok());
    stats->BindBlob(1, stats_blob.data(), stats_blob.size());
    ASSERT_TRUE(stats->Run().ok());
  }
  // WHEN the store opens it
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  StatusOr<std::unique_ptr<Database>> db = Database::OpenReadOnly(t.path());
  ASSERT_TRUE(db.ok()) << db.status().ToString();
  // THEN the views say 'finished', as the CLI does, and device_trends (which keeps finished
  // campaigns) has its four quantities
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_results WHERE campaign_state = 'finished'"), 1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_summary WHERE campaign_state = 'finished'"), 1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM device_trends WHERE device_serial = 'SN-7'"), 4);
  // the run's U and k are columns, exactly the blob's
  StatusOr<Statement> r = (*db)->Prepare(
      "SELECT sensitivity_expanded_u_db, sensitivity_k, phase_expanded_u_deg, phase_k, "
      "relative_drift_expanded_u_pct_s, relative_drift_k, tilt_offset_expanded_u_deg, tilt_offset_k, "
      "tilt_offset_deg, tracking_phase_deg, seed, device_serial FROM point_results");
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  ASSERT_TRUE(*r->Step());
  const double expected[8] = {3.1e-4, 2.0, 0.9, 2.1, 0.03, 2.2, 0.008, 2.3};
  for (int k = 0; k < 8; ++k) EXPECT_EQ(r->ColumnDouble(k), expected[k]) << k;
  EXPECT_EQ(r->ColumnDouble(8), 0.002);
  EXPECT_EQ(r->ColumnDouble(9), -0.01);
  // A seed of 2^63 or more, stored as SQLite's signed integer, reads as the API's uint64.
  EXPECT_EQ(r->ColumnText(10), "9759301770353396681");
  EXPECT_EQ(r->ColumnText(11), "SN-7");
  // and the statistics' std, amplitudes and gain are columns of point_summary, exactly the blob's
  StatusOr<Statement> q = (*db)->Prepare(
      "SELECT phase_deg_std, relative_drift_pct_s_std, platform_amplitude_deg, platform_amplitude_deg_std, "
      "sensor_amplitude_deg, sensor_amplitude_deg_std, tracking_gain FROM point_summary");
  ASSERT_TRUE(q.ok()) << q.status().ToString();
  ASSERT_TRUE(*q->Step());
  EXPECT_EQ(q->ColumnDouble(0), roll.phase_deg_std());
  EXPECT_EQ(q->ColumnDouble(1), roll.relative_drift_pct_s_std());
  EXPECT_EQ(q->ColumnDouble(2), roll.platform_amplitude_deg());
  EXPECT_EQ(q->ColumnDouble(3), roll.platform_amplitude_deg_std());
  EXPECT_EQ(q->ColumnDouble(4), roll.sensor_amplitude_deg());
  EXPECT_EQ(q->ColumnDouble(5), roll.sensor_amplitude_deg_std());
  EXPECT_EQ(q->ColumnDouble(6), roll.tracking_gain());
  // point_figures carries each quantity's std (none kept for the tilt offset)
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_figures WHERE quantity = 'phase' AND std = 0.021"), 1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_figures WHERE quantity = 'relative_drift' AND "
                             "std = 0.017"), 1);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM point_figures WHERE quantity = 'tilt_offset' AND "
                             "std IS NULL"), 1);
}

TEST(CampaignStore, ListsCampaignsByIdPrefix) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  for (const char* id : {"cmp-1a2b", "cmp-1a2c", "cmp-9f00", "cmp-%_x"}) {
    ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign(id, "alice", "")).ok());
  }
  auto ids = [&](const std::string& prefix) {
    CampaignQuery q;
    q.campaign_id_prefix = prefix;
    std::set<std::string> out;
    StatusOr<CampaignPage> page = (*store)->ListCampaigns(q);
    if (!page.ok()) return out;
    for (const v1::Campaign& c : page->campaigns) out.insert(c.campaign_id());
    return out;
  };
  EXPECT_EQ(ids("cmp-1a"), (std::set<std::string>{"cmp-1a2b", "cmp-1a2c"}));
  EXPECT_EQ(ids("cmp-1a2c"), (std::set<std::string>{"cmp-1a2c"}));
  EXPECT_EQ(ids("cmp-9"), (std::set<std::string>{"cmp-9f00"}));
  EXPECT_EQ(ids("cmp-%"), (std::set<std::string>{"cmp-%_x"}));  // no LIKE wildcards
  EXPECT_TRUE(ids("1a").empty());                              // a prefix, not a substring
  CampaignQuery too_long;
  too_long.campaign_id_prefix = std::string(65, 'c');
  EXPECT_EQ((*store)->ListCampaigns(too_long).status().code(), StatusCode::kInvalidArgument);
}

TEST(CampaignStore, RequestIdsBelongToTheirSubmitter) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-a", "alice", "same")).ok());
  ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-b", "bob", "same")).ok());
  EXPECT_EQ(*(*store)->FindRequest("rig", "alice", "same"), std::optional<std::string>("cmp-a"));
  EXPECT_EQ(*(*store)->FindRequest("rig", "bob", "same"), std::optional<std::string>("cmp-b"));
  EXPECT_FALSE((*(*store)->FindRequest("rig", "carol", "same")).has_value());
}

TEST(CampaignStore, PageTokensAreStrictAndPagesAreBoundedInBytes) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  // GIVEN 30 campaigns with 200-byte names
  for (int i = 0; i < 30; ++i) {
    v1::Campaign c = MakeCampaign("cmp-" + std::to_string(i), "alice", "", std::string(200, 'n'));
    c.set_submitted_unix_s(i);
    ASSERT_TRUE((*store)->InsertCampaign(c).ok());
  }
  // WHEN pages are read with a 2 KiB bound, THEN each page stays under it and together they
  // hold every campaign once
  CampaignQuery request;
  request.page_size = 1000;
  request.max_page_bytes = 2048;
  std::set<std::string> seen;
  int pages = 0;
  while (true) {
    StatusOr<CampaignPage> page = (*store)->ListCampaigns(request);
    ASSERT_TRUE(page.ok()) << page.status().ToString();
    v1::ListCampaignsResponse response;  // as the server sends it
    for (const v1::Campaign& c : page->campaigns) *response.add_campaigns() = c;
    response.set_next_page_token(page->next_page_token);
    EXPECT_LE(response.ByteSizeLong(), 2048u);
    EXPECT_GE(page->campaigns.size(), 1u);
    for (const v1::Campaign& c : page->campaigns) EXPECT_TRUE(seen.insert(c.campaign_id()).second);
    ++pages;
    if (page->next_page_token.empty()) break;
    request.page_token = page->next_page_token;
  }
  EXPECT_EQ(seen.size(), 30u);
  EXPECT_GT(pages, 2);
  // Tokens the store did not make, and unknown states, are refused.
  for (const char* token : {"5abc", " 7", "1e3", "-1", "+3", "07", "00", "99999999999999999999"}) {
    CampaignQuery bad;
    bad.page_token = token;
    EXPECT_EQ((*store)->ListCampaigns(bad).status().code(), StatusCode::kInvalidArgument) << token;
  }
  CampaignQuery bad_state;
  bad_state.states.push_back(99);
  EXPECT_EQ((*store)->ListCampaigns(bad_state).status().code(), StatusCode::kInvalidArgument);
}

TEST(CampaignStore, StreamedChunksJoinTheirRunAndDropWhenItDoesNotFinish) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-1", "alice", "")).ok());
  const std::vector<std::string> columns = {"t_s", "x"};
  auto chunk = [&](int index) {
    std::vector<double> rows;
    for (int k = 0; k < kTraceChunkSamples; ++k) {
      const int n = index * kTraceChunkSamples + k;
      rows.insert(rows.end(), {n * 1e-3, std::sin(n * 0.1)});
    }
    return rows;
  };
  // GIVEN a run that streamed two full chunks and keeps 100 samples for its end
  (*store)->QueueTraceChunk("cmp-1", 0, 0, "platform", 0, columns, chunk(0));
  (*store)->QueueTraceChunk("cmp-1", 0, 0, "platform", 1, columns, chunk(1));
  RunRecord run;
  run.campaign_id = "cmp-1";
  run.point.set_motion("classical");
  TraceData rest{"platform", columns, {}};
  for (int k = 0; k < 100; ++k) {
    const int n = 2 * kTraceChunkSamples + k;
    rest.row_major.insert(rest.row_major.end(), {n * 1e-3, std::sin(n * 0.1)});
  }
  rest.first_chunk = 2;
  run.traces.push_back(rest);
  // WHEN the run is stored
  ASSERT_TRUE((*store)->InsertRun(run).ok());
  // THEN its trace reads back whole and in order
  TraceQuery request;
  request.campaign_id = "cmp-1";
  request.stream = "platform";
  StatusOr<v1::PointTrace> trace = (*store)->Trace(request);
  ASSERT_TRUE(trace.ok()) << trace.status().ToString();
  ASSERT_EQ(trace->values_size(), 2 * (2 * kTraceChunkSamples + 100));
  for (int n = 0; n < 2 * kTraceChunkSamples + 100; n += 997) {
    EXPECT_DOUBLE_EQ(trace->values(2 * n), n * 1e-3) << n;
    EXPECT_DOUBLE_EQ(trace->values(2 * n + 1), std::sin(n * 0.1)) << n;
  }
  // ... and chunks of a run that never finished are dropped
  (*store)->QueueTraceChunk("cmp-1", 1, 0, "platform", 0, columns, chunk(0));
  ASSERT_TRUE((*store)->DropPendingTraces().ok());
  StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
  ASSERT_TRUE(db.ok());
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM pending_trace_chunks"), 0);
  EXPECT_EQ(Count(db->get(), "SELECT COUNT(*) FROM trace_chunks"), 3);
}

TEST(CampaignStore, ARunWithAChunkMissingIsNotStored) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-1", "alice", "")).ok());
  // GIVEN a run whose traces say two chunks were streamed, of which only one reached the store
  const std::vector<std::string> columns = {"t_s", "x"};
  (*store)->QueueTraceChunk("cmp-1", 0, 0, "platform", 0, columns,
                            std::vector<double>(2 * kTraceChunkSamples, 1.0));
  RunRecord run;
  run.campaign_id = "cmp-1";
  run.point.set_motion("classical");
  run.traces.push_back(TraceData{"platform", columns, {0.0, 1.0}});
  run.traces.back().first_chunk = 2;
  // WHEN it is stored, THEN it is refused whole, naming what is missing
  const Status refused = (*store)->InsertRun(run);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("streamed 1 of its 2 chunks"), std::string::npos)
      << refused.message();
  EXPECT_TRUE((*(*store)->FinishedRuns("cmp-1")).empty());
  // ... and the next, complete run is not blamed for it
  ASSERT_TRUE((*store)->DropPendingTraces().ok());
  run.traces.back().first_chunk = 0;
  EXPECT_TRUE((*store)->InsertRun(run).ok());
}

TEST(CampaignStore, ATraceAnswerIsBoundedAndNamesTheDecimationThatFits) {
  TempDb t;
  StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
  ASSERT_TRUE(store.ok());
  ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-1", "alice", "")).ok());
  // GIVEN a stored 21-column trace of 110,000 samples (17.6 MiB of values)
  RunRecord run;
  run.campaign_id = "cmp-1";
  run.point.set_motion("classical");
  std::vector<std::string> columns;
  for (int c = 0; c < 21; ++c) columns.push_back("c" + std::to_string(c));
  run.traces.push_back(TraceData{"platform", columns, std::vector<double>(21 * 110000, 0.5)});
  ASSERT_TRUE((*store)->InsertRun(run).ok());
  TraceQuery request;
  request.campaign_id = "cmp-1";
  // WHEN it is asked for whole, THEN the answer says which decimation fits
  const StatusOr<v1::PointTrace> whole = (*store)->Trace(request);
  ASSERT_EQ(whole.status().code(), StatusCode::kResourceExhausted);
  EXPECT_NE(whole.status().message().find("ask for decimation 2 or more"), std::string::npos)
      << whole.status().message();
  request.decimation = 2;
  const StatusOr<v1::PointTrace> half = (*store)->Trace(request);
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  EXPECT_EQ(half->samples(), 55000);
}

TEST(CampaignStore, ATraceWithAMissingOrMisshapenChunkIsRefusedNotShifted) {
  TempDb t;
  {
    StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-1", "alice", "")).ok());
    // GIVEN a stored trace of three chunks
    RunRecord run;
    run.campaign_id = "cmp-1";
    run.point.set_motion("classical");
    run.traces.push_back(TraceData{"platform", {"t_s", "x_m"}, std::vector<double>(2 * 3 * kTraceChunkSamples, 1.0)});
    ASSERT_TRUE((*store)->InsertRun(run).ok());
    TraceQuery whole;
    whole.campaign_id = "cmp-1";
    ASSERT_EQ((*store)->Trace(whole)->samples(), 3 * kTraceChunkSamples);
  }
  auto damaged = [&](const char* sql) {
    StatusOr<std::unique_ptr<Database>> db = Database::Open(t.path());
    EXPECT_TRUE((*db)->Execute(sql).ok());
    db->reset();
    StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
    TraceQuery q;
    q.campaign_id = "cmp-1";
    return (*store)->Trace(q).status();
  };
  // WHEN a chunk's row claims other samples, THEN the trace is DATA_LOSS naming the chunk
  Status s = damaged("UPDATE trace_chunks SET samples = samples - 1 WHERE chunk_index = 1");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("platform trace chunk 1 of campaign 'cmp-1' point 0 replicate 0"), std::string::npos)
      << s.message();
  // and one with other columns, and a missing middle chunk
  s = damaged("UPDATE trace_chunks SET samples = samples + 1, columns = 't_s,y_m' WHERE chunk_index = 1");
  EXPECT_NE(s.message().find("its columns differ"), std::string::npos) << s.message();
  s = damaged("DELETE FROM trace_chunks WHERE chunk_index = 1");
  EXPECT_EQ(s.code(), StatusCode::kDataLoss);
  EXPECT_NE(s.message().find("chunk 1 is missing"), std::string::npos) << s.message();
}

TEST(CampaignStore, CrashesAndRigStateAreDurable) {
  TempDb t;
  {
    StatusOr<std::unique_ptr<CampaignStore>> store = CampaignStore::Open(t.path());
    ASSERT_TRUE(store.ok());
    ASSERT_TRUE((*store)->InsertCampaign(MakeCampaign("cmp-1", "alice", "")).ok());
    EXPECT_EQ(*(*store)->RecordCrash("cmp-1"), 1);
    EXPECT_EQ(*(*store)->RecordCrash("cmp-1"), 2);
    EXPECT_EQ((*store)->RecordCrash("cmp-nope").status().code(), StatusCode::kNotFound);
    ASSERT_TRUE((*store)->SetMeta("latched_fault", "watchdog: leg 1").ok());
  }
  StatusOr<std::unique_ptr<CampaignStore>> again = CampaignStore::Open(t.path());
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(*(*again)->GetMeta("latched_fault"), "watchdog: leg 1");
  EXPECT_EQ(*(*again)->RecordCrash("cmp-1"), 3);
  ASSERT_TRUE((*again)->SetMeta("latched_fault", "").ok());
  EXPECT_EQ(*(*again)->GetMeta("latched_fault"), "");
}

}  // namespace
}  // namespace conelab::storage
