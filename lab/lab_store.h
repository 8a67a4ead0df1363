// conelab-labd's SQLite store: the lab's campaigns (the spec as resolved, state, where it runs)
// and every point's results pulled from its rigs, each with the rig that ran it. The public view
// `point_results` has the columns of a rig's (docs/sql.md), rig_id the rig that ran the point.
// One connection behind a mutex: every method is thread-safe; every write is one transaction.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "conelab/v1/lab_service.pb.h"
#include "core/common/status.h"
#include "storage/sqlite.h"

namespace conelab::lab {

// A lab campaign as stored: its public message and what the lab needs to run it.
struct LabCampaignRow {
  v1::LabCampaign campaign;   // points_done and queue_position are derived, not stored
  v1::CampaignSpec spec;      // resolved: the preset expanded, overrides applied
  v1::Pacing pacing = v1::PACING_UNSPECIFIED;
  std::vector<std::string> tags;
  std::string request_id;
  int64_t sequence = 0;       // submission order
};

// One health check of a rig: its S and phase (roll, pitch), whether it passed, why not.
struct HealthCheckRow {
  std::string rig_id;
  double unix_s = 0.0;
  bool passed = false;
  std::array<double, 4> values{};  // S roll, S pitch [dB], phase roll, phase pitch [deg]
  std::string note;
};

class LabStore {
 public:
  static StatusOr<std::unique_ptr<LabStore>> Open(const std::string& path);

  // Inserts a new campaign; its sequence is assigned. ALREADY_EXISTS (with the existing id in
  // *existing_id) when (submitter, request_id) was used before.
  Status Insert(LabCampaignRow* row, std::string* existing_id);
  // Writes the row's mutable fields: state, rig, rig campaign, times, error.
  Status Update(const LabCampaignRow& row);
  // Every campaign, in submission order.
  StatusOr<std::vector<LabCampaignRow>> LoadAll();
  // Stores point `result.point_index()` of the campaign (results carry their rig_id), replacing
  // one in progress; a point the lab holds finished (with its statistics) is kept: false then.
  // Each point is the lab's once, from the first rig that finished it.
  StatusOr<bool> PutPoint(const std::string& campaign_id, const v1::PointResult& result);
  // A shard of a point's replicates: its runs (numbered as in the whole campaign, replicates
  // [first, first + count)) replace that range in the stored point, the other shards' runs
  // stay; once all `total` replicates are in, the point's statistics are computed from its
  // runs in the rig's order (replicate, roll before pitch) — one rig's numbers. A finished point
  // is kept (false).
  StatusOr<bool> MergeReplicates(const std::string& campaign_id, const v1::PointResult& runs,
                                 int first, int count, int total);
  StatusOr<std::vector<v1::PointResult>> Points(const std::string& campaign_id);
  // The indices of the campaign's finished points, and (count > 0) of the points holding every
  // replicate of [first, first + count): without reading the stored results.
  StatusOr<std::set<int>> FinishedPoints(const std::string& campaign_id, int first, int count);
  // The rigs' states the lab's staff set (SetRigState): rig id -> (state, reason).
  Status PutHealthCheck(const HealthCheckRow& row);
  StatusOr<std::vector<HealthCheckRow>> HealthChecks(const std::string& rig_id);
  Status PutRigState(const std::string& rig_id, const std::string& state, const std::string& reason);
  StatusOr<std::map<std::string, std::pair<std::string, std::string>>> RigStates();

 private:
  explicit LabStore(std::unique_ptr<storage::Database> db) : db_(std::move(db)) {}
  // Within a transaction (mutex_ held): the stored point, and writing one with its axis rows.
  StatusOr<std::optional<v1::PointResult>> Held(const std::string& campaign_id, int point_index);
  Status Write(const std::string& campaign_id, const v1::PointResult& result);
  // At Open: lab_points.finished added to a database from before it, and re-derived for rows
  // not marked (an earlier labd writes 0).
  Status AddFinishedColumn();
  // At Open: the columns schema 7 of the public views added (a database from before them gets
  // them, and its points' rows are written again from the stored results).
  Status AddSchema7Columns();
  Status FillViewTables();
  // The public views' tables (caller holds the transaction).
  Status PutTimes(const v1::LabCampaign& c);
  Status PutStats(const std::string& campaign_id, const v1::PointResult& result);
  Status PutAxisResults(const std::string& campaign_id, const v1::PointResult& result);
  // The (campaign id, point) pairs a query of (campaign_id, result BLOB) rows reads, those that
  // parse.
  StatusOr<std::vector<std::pair<std::string, v1::PointResult>>> StoredPoints(const char* sql);
  std::mutex mutex_;
  std::unique_ptr<storage::Database> db_;
};

}  // namespace conelab::lab
