// The store's reads, on the reader connection (storage/campaign_store.h).
#include <algorithm>
#include <cmath>
#include <map>

#include "core/common/format.h"
#include "storage/campaign_rows.h"
#include "core/math/units.h"
#include "storage/campaign_store.h"
#include "storage/trace_codec.h"

namespace conelab::storage {

using rows::CampaignFromRow;
using rows::kCampaignColumns;
using rows::Split;
using rows::StateName;

StatusOr<int> CampaignStore::CountActive(const std::string& rig_id, const std::string& submitter) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> q = reader_db_->Prepare(
      "SELECT COUNT(*) FROM campaigns WHERE rig_id = ? AND submitter = ? AND state IN "
      "('CAMPAIGN_STATE_QUEUED', 'CAMPAIGN_STATE_RUNNING')");
  if (!q.ok()) return q.status();
  q->Bind(1, rig_id).Bind(2, submitter);
  StatusOr<bool> row = q->Step();
  if (!row.ok()) return row.status();
  return static_cast<int>(q->ColumnInt(0));
}

StatusOr<v1::Campaign> CampaignStore::GetCampaign(const std::string& id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(std::string("SELECT ") + kCampaignColumns +
                                              " FROM campaigns WHERE campaign_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  StatusOr<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return NotFound("campaign '" + id + "' not found");
  return CampaignFromRow(*s);
}

StatusOr<std::optional<std::string>> CampaignStore::FindRequest(const std::string& rig_id,
                                                                const std::string& submitter,
                                                                const std::string& request_id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT campaign_id FROM campaigns WHERE rig_id = ? AND submitter = ? AND request_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, rig_id).Bind(2, submitter).Bind(3, request_id);
  StatusOr<bool> row = s->Step();
  if (!row.ok()) return row.status();
  if (!*row) return std::optional<std::string>();
  return std::optional<std::string>(s->ColumnText(0));
}

StatusOr<CampaignPage> CampaignStore::ListCampaigns(const CampaignQuery& r) {
  const int page = r.page_size <= 0 ? 50 : std::min(r.page_size, 1000);
  // The page token is the offset of the next page (opaque to clients): decimal digits only.
  long offset = 0;
  if (!r.page_token.empty()) {
    const std::string& token = r.page_token;
    // As the server writes them: no sign, no leading zero ("07" is not one it returned).
    const bool digits = token.size() <= 15 && (token.size() == 1 || token[0] != '0') &&
                        std::all_of(token.begin(), token.end(),
                                    [](char ch) { return ch >= '0' && ch <= '9'; });
    if (!digits) return InvalidArgument("page_token is not one this server returned");
    offset = std::stol(token);
  }
  for (const int state : r.states) {
    if (!v1::CampaignState_IsValid(state) || state == v1::CAMPAIGN_STATE_UNSPECIFIED) {
      return InvalidArgument("states: unknown campaign state " + std::to_string(state));
    }
  }
  if (r.name_contains.size() > 256) {
    return InvalidArgument("name_contains must be at most 256 bytes, got " +
                           std::to_string(r.name_contains.size()));
  }
  if (r.campaign_id_prefix.size() > 64) {
    return InvalidArgument("campaign_id_prefix must be at most 64 bytes, got " +
                           std::to_string(r.campaign_id_prefix.size()));
  }
  for (const auto& [name, text] : {std::pair<const char*, const std::string&>{"submitter", r.submitter},
                                   {"device_serial", r.device_serial}, {"device", r.device}}) {
    if (text.size() > 256) {
      return InvalidArgument(std::string(name) + " must be at most 256 bytes, got " + std::to_string(text.size()));
    }
  }
  for (const auto& [name, t] : {std::pair<const char*, double>{"submitted_after_unix_s", r.submitted_after_unix_s},
                                {"submitted_before_unix_s", r.submitted_before_unix_s}}) {
    if (!std::isfinite(t) || t < 0.0) {
      return InvalidArgument(std::string(name) + " must be a finite time >= 0 (0: unbounded), got " + FormatNumber(t));
    }
  }
  std::string sql = std::string("SELECT ") + kCampaignColumns + " FROM campaigns WHERE 1";
  if (!r.submitter.empty()) sql += " AND submitter = ?";
  if (!r.device_serial.empty()) sql += " AND device_serial = ?";
  if (!r.device.empty()) sql += " AND COALESCE(NULLIF(json_extract(spec_json, '$.device'), ''), 'bw-vg500') = ?";
  if (r.submitted_after_unix_s > 0.0) sql += " AND submitted_unix_s >= ?";
  if (r.submitted_before_unix_s > 0.0) sql += " AND submitted_unix_s < ?";
  if (!r.states.empty()) {
    sql += " AND state IN (";
    for (size_t i = 0; i < r.states.size(); ++i) sql += i ? ", ?" : "?";
    sql += ")";
  }
  if (!r.name_contains.empty()) sql += " AND instr(name, ?) > 0";
  if (!r.campaign_id_prefix.empty()) sql += " AND instr(campaign_id, ?) = 1";
  sql += " ORDER BY submitted_unix_s DESC, campaign_id LIMIT ? OFFSET ?";
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(sql);
  if (!s.ok()) return s.status();
  int k = 1;
  if (!r.submitter.empty()) s->Bind(k++, r.submitter);
  if (!r.device_serial.empty()) s->Bind(k++, r.device_serial);
  if (!r.device.empty()) s->Bind(k++, r.device);
  if (r.submitted_after_unix_s > 0.0) s->Bind(k++, r.submitted_after_unix_s);
  if (r.submitted_before_unix_s > 0.0) s->Bind(k++, r.submitted_before_unix_s);
  for (const int state : r.states) s->Bind(k++, StateName(static_cast<v1::CampaignState>(state)));
  if (!r.name_contains.empty()) s->Bind(k++, r.name_contains);
  if (!r.campaign_id_prefix.empty()) s->Bind(k++, r.campaign_id_prefix);
  s->Bind(k, page + 1);
  s->Bind(k + 1, static_cast<int64_t>(offset));
  CampaignPage out;
  size_t bytes = 0;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::Campaign c = CampaignFromRow(*s);
    c.clear_spec();  // lists stay small; GetCampaign has it
    // A page ends at `page` campaigns or before it would grow past max_page_bytes (but holds
    // at least one campaign): every default client can read it.
    const size_t size = c.ByteSizeLong() + 8;  // as a repeated field of the response
    const int held = static_cast<int>(out.campaigns.size());
    const bool full = held == page || (held > 0 && bytes + size > r.max_page_bytes);
    if (full) {
      out.next_page_token = std::to_string(offset + held);
      break;
    }
    bytes += size;
    out.campaigns.push_back(std::move(c));
  }
  return out;
}

StatusOr<std::vector<std::string>> CampaignStore::QueuedCampaigns(const std::string& rig_id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT campaign_id FROM campaigns WHERE rig_id = ? AND state = 'CAMPAIGN_STATE_QUEUED' "
      "ORDER BY priority DESC, submitted_unix_s, rowid");
  if (!s.ok()) return s.status();
  s->Bind(1, rig_id);
  std::vector<std::string> out;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) return out;
    out.push_back(s->ColumnText(0));
  }
}

StatusOr<std::set<std::pair<int, int>>> CampaignStore::FinishedRuns(const std::string& id) {
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> s =
      reader_db_->Prepare("SELECT point_index, replicate FROM runs WHERE campaign_id = ?");
  if (!s.ok()) return s.status();
  s->Bind(1, id);
  std::set<std::pair<int, int>> out;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) return out;
    out.insert({static_cast<int>(s->ColumnInt(0)), static_cast<int>(s->ColumnInt(1))});
  }
}

StatusOr<v1::CampaignResults> CampaignStore::Results(const std::string& id) {
  StatusOr<v1::Campaign> campaign = GetCampaign(id);
  if (!campaign.ok()) return campaign.status();
  v1::CampaignResults out;
  out.set_campaign_id(id);
  out.set_rig_id(campaign->rig_id());
  out.set_state(campaign->state());
  std::lock_guard<std::mutex> lock(reader_mutex_);
  StatusOr<Statement> points = reader_db_->Prepare(
      "SELECT point_index, motion, freq_hz, freq_x_hz, freq_y_hz, cone_angle_deg, "
      "IFNULL(settle_s, 0), IFNULL(window_s, 0), IFNULL(filter_time_constant_s, 0) "
      "FROM points WHERE campaign_id = ? "
      "ORDER BY point_index");
  if (!points.ok()) return points.status();
  points->Bind(1, id);
  std::map<int, int> slot;  // point_index -> position in out.points
  while (true) {
    StatusOr<bool> row = points->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    v1::PointResult* p = out.add_points();
    p->set_point_index(static_cast<int>(points->ColumnInt(0)));
    p->set_motion(points->ColumnText(1));
    p->set_freq_hz(points->ColumnDouble(2));
    p->set_freq_x_hz(points->ColumnDouble(3));
    p->set_freq_y_hz(points->ColumnDouble(4));
    p->set_cone_angle_deg(points->ColumnDouble(5));
    p->set_settle_s(points->ColumnDouble(6));
    p->set_window_s(points->ColumnDouble(7));
    p->set_filter_time_constant_s(points->ColumnDouble(8));
    // A swing's axis, an attitude cone's deflection and a reversed cone are in the campaign's
    // spec (the points table predates them), as a local sweep reports them (the deflection
    // through the same degrees -> radians -> degrees as the planned point's header).
    const int index = p->point_index();
    if (index >= 0 && index < campaign->spec().points_size()) {
      const v1::TestPoint& spec = campaign->spec().points(index);
      if (p->motion() == "turntable") {
        if (spec.axis() == v1::SWING_AXIS_ROLL) p->set_swing_axis("roll");
        if (spec.axis() == v1::SWING_AXIS_PITCH) p->set_swing_axis("pitch");
      }
      if (p->motion() == "attitude") {
        v1::Deflection* d = p->mutable_deflection();
        d->set_phi_deg(RadToDeg(DegToRad(spec.deflection().phi_deg())));
        d->set_theta_deg(RadToDeg(DegToRad(spec.deflection().theta_deg())));
        d->set_psi_deg(RadToDeg(DegToRad(spec.deflection().psi_deg())));
      }
      p->set_reversed(spec.reversed());
    }
    slot[p->point_index()] = out.points_size() - 1;
  }
  StatusOr<Statement> axes = reader_db_->Prepare(
      "SELECT point_index, replicate, axis, freq_hz, platform_amplitude_deg, sensor_amplitude_deg, "
      "sensitivity_db, phase_deg, relative_drift_pct_s, residual_rms_deg, command_amplitude_deg, "
      "tracking_gain, tracking_phase_deg, platform_drift_deg_s, sensor_drift_deg_s, "
      "IFNULL(sensitivity_u_db, 0), IFNULL(phase_u_deg, 0), IFNULL(relative_drift_u_pct_s, 0), "
      "IFNULL(tilt_offset_deg, 0), IFNULL(tilt_offset_u_deg, 0), IFNULL(uncertainty, x'') "
      "FROM axis_results WHERE campaign_id = ? ORDER BY point_index, replicate, axis DESC");
  if (!axes.ok()) return axes.status();
  axes->Bind(1, id);
  while (true) {
    StatusOr<bool> row = axes->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    const auto it = slot.find(static_cast<int>(axes->ColumnInt(0)));
    if (it == slot.end()) continue;
    v1::AxisResult* a = out.mutable_points(it->second)->add_runs();
    a->set_replicate(static_cast<int>(axes->ColumnInt(1)));
    a->set_axis(axes->ColumnText(2));
    a->set_freq_hz(axes->ColumnDouble(3));
    a->set_platform_amplitude_deg(axes->ColumnDouble(4));
    a->set_sensor_amplitude_deg(axes->ColumnDouble(5));
    a->set_sensitivity_db(axes->ColumnDouble(6));
    a->set_phase_deg(axes->ColumnDouble(7));
    a->set_relative_drift_pct_s(axes->ColumnDouble(8));
    a->set_residual_rms_deg(axes->ColumnDouble(9));
    a->set_command_amplitude_deg(axes->ColumnDouble(10));
    a->set_tracking_gain(axes->ColumnDouble(11));
    a->set_tracking_phase_deg(axes->ColumnDouble(12));
    a->set_platform_drift_deg_s(axes->ColumnDouble(13));
    a->set_sensor_drift_deg_s(axes->ColumnDouble(14));
    a->set_sensitivity_u_db(axes->ColumnDouble(15));
    a->set_phase_u_deg(axes->ColumnDouble(16));
    a->set_relative_drift_u_pct_s(axes->ColumnDouble(17));
    a->set_tilt_offset_deg(axes->ColumnDouble(18));
    a->set_tilt_offset_u_deg(axes->ColumnDouble(19));
    if (!a->mutable_uncertainty()->ParseFromString(axes->ColumnBlob(20))) {
      return Status(StatusCode::kDataLoss, "campaign " + id + ": an uncertainty budget does not parse");
    }
  }
  StatusOr<Statement> stats = reader_db_->Prepare(
      "SELECT point_index, stats FROM replicate_stats WHERE campaign_id = ? "
      "ORDER BY point_index, axis DESC");
  if (!stats.ok()) return stats.status();
  stats->Bind(1, id);
  while (true) {
    StatusOr<bool> row = stats->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    const auto it = slot.find(static_cast<int>(stats->ColumnInt(0)));
    if (it == slot.end()) continue;
    out.mutable_points(it->second)->add_stats()->ParseFromString(stats->ColumnBlob(1));
  }
  return out;
}

StatusOr<v1::PointTrace> CampaignStore::Trace(const TraceQuery& r) {
  const std::string stream = r.stream.empty() ? "platform" : r.stream;
  if (stream != "platform" && stream != "tilt") {
    return InvalidArgument("stream must be 'platform' or 'tilt', got " + QuoteForMessage(stream));
  }
  const int decimation = std::max(1, r.decimation);
  std::lock_guard<std::mutex> lock(reader_mutex_);
  {
    // A response is bounded: past kMaxTraceResponseBytes the caller is told the decimation
    // that fits, before anything is decoded.
    StatusOr<Statement> size = reader_db_->Prepare(
        "SELECT COALESCE(SUM(samples), 0), COALESCE(MAX(length(columns) - length(replace(columns, "
        "',', '')) + 1), 0) FROM trace_chunks WHERE campaign_id = ? AND point_index = ? AND "
        "replicate = ? AND stream = ?");
    if (!size.ok()) return size.status();
    size->Bind(1, r.campaign_id).Bind(2, r.point_index).Bind(3, r.replicate).Bind(4, stream);
    StatusOr<bool> row = size->Step();
    if (!row.ok()) return row.status();
    const int64_t samples = size->ColumnInt(0), columns = size->ColumnInt(1);
    const int64_t bytes = (samples / decimation + 1) * columns * 8;
    if (bytes > kMaxTraceResponseBytes) {
      const int64_t fits = (samples * columns * 8) / kMaxTraceResponseBytes + 1;
      return ResourceExhausted("the " + stream + " trace holds " + std::to_string(samples) +
                               " samples of " + std::to_string(columns) + " columns (" +
                               std::to_string(bytes >> 20) + " MiB at decimation " +
                               std::to_string(decimation) + "); ask for decimation " +
                               std::to_string(fits) + " or more");
    }
  }
  StatusOr<Statement> s = reader_db_->Prepare(
      "SELECT columns, data, chunk_index, samples FROM trace_chunks WHERE campaign_id = ? AND "
      "point_index = ? AND replicate = ? AND stream = ? ORDER BY chunk_index");
  if (!s.ok()) return s.status();
  s->Bind(1, r.campaign_id).Bind(2, r.point_index).Bind(3, r.replicate).Bind(4, stream);
  v1::PointTrace out;
  out.set_stream(stream);
  long sample = 0;
  int64_t chunks = 0;
  std::string columns_text;
  while (true) {
    StatusOr<bool> row = s->Step();
    if (!row.ok()) return row.status();
    if (!*row) break;
    // Every chunk of the run, in order, each with the first one's columns and the samples its
    // row says: anything else would shift values between columns or times without a word.
    const int64_t index = s->ColumnInt(2);
    const std::string where = stream + " trace chunk " + std::to_string(index) + " of campaign '" + r.campaign_id +
                              "' point " + std::to_string(r.point_index) + " replicate " + std::to_string(r.replicate);
    if (index != chunks) return Status(StatusCode::kDataLoss, where + ": chunk " + std::to_string(chunks) + " is missing");
    ++chunks;
    if (out.columns_size() == 0) {
      columns_text = s->ColumnText(0);
      for (const std::string& c : Split(columns_text)) out.add_columns(c);
    } else if (s->ColumnText(0) != columns_text) {
      return Status(StatusCode::kDataLoss, where + ": its columns differ from the first chunk's");
    }
    StatusOr<TraceChunk> chunk = DecodeTraceChunk(s->ColumnBlob(1));
    if (!chunk.ok()) return Status(chunk.status().code(), where + ": " + chunk.status().message());
    if (chunk->columns != out.columns_size() || chunk->samples != s->ColumnInt(3)) {
      return Status(StatusCode::kDataLoss, where + ": holds " + std::to_string(chunk->samples) + " samples of " +
                                               std::to_string(chunk->columns) + " columns, its row says " +
                                               std::to_string(s->ColumnInt(3)) + " of " +
                                               std::to_string(out.columns_size()));
    }
    for (int i = 0; i < chunk->samples; ++i, ++sample) {
      if (sample % decimation != 0) continue;
      for (int c = 0; c < chunk->columns; ++c) {
        out.add_values(chunk->row_major[static_cast<size_t>(i) * static_cast<size_t>(chunk->columns) + static_cast<size_t>(c)]);
      }
      out.set_samples(out.samples() + 1);
    }
  }
  if (out.columns_size() == 0) {
    StatusOr<Statement> known = reader_db_->Prepare("SELECT 1 FROM campaigns WHERE campaign_id = ?");
    if (!known.ok()) return known.status();
    known->Bind(1, r.campaign_id);
    StatusOr<bool> found = known->Step();
    if (!found.ok()) return found.status();
    if (!*found) return NotFound("campaign " + QuoteForMessage(r.campaign_id) + " not found");
    return NotFound("no " + stream + " trace for campaign '" + r.campaign_id + "' point " +
                    std::to_string(r.point_index) + " replicate " +
                    std::to_string(r.replicate));
  }
  return out;
}

}  // namespace conelab::storage
