#include "lab/lab.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <set>

#include <spdlog/spdlog.h>

#include "core/common/format.h"
#include "core/math/units.h"
#include "proto/convert/geometry_convert.h"
#include "proto/convert/json_message.h"
#include "proto/convert/results_convert.h"
#include "rig/plan.h"
#include "rig/twin/twin_rig.h"

namespace conelab::lab {
namespace {

double UnixS() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// A lab campaign id: "lab-" and 16 random hex digits (unique across labs and restarts).
std::string NewCampaignId() {
  std::random_device device;
  const uint64_t value = (static_cast<uint64_t>(device()) << 32) ^ device();
  char text[32];
  std::snprintf(text, sizeof text, "lab-%016llx", static_cast<unsigned long long>(value));
  return text;
}

bool Terminal(v1::CampaignState s) {
  return s == v1::CAMPAIGN_STATE_FINISHED || s == v1::CAMPAIGN_STATE_CANCELLED ||
         s == v1::CAMPAIGN_STATE_FAILED || s == v1::CAMPAIGN_STATE_INTERRUPTED;
}

// The campaign whose results hold a lab campaign's points: its own, or its parent's (a shard).
const std::string& ResultsId(const v1::LabCampaign& c) {
  return c.parent_campaign_id().empty() ? c.campaign_id() : c.parent_campaign_id();
}

// Attempt `number` of the campaign; nullptr when it has none of that number (a campaign stored
// before attempts were recorded).
const v1::LabAttempt* FindAttempt(const v1::LabCampaign& c, int number) {
  for (const v1::LabAttempt& a : c.attempts()) {
    if (a.attempt() == number) return &a;
  }
  return nullptr;
}

// Point k of attempt `a`'s rig campaign as the index of the point in the lab's results (the
// campaign's own index, or its parent's for a shard); -1 when out of range. Without an attempt
// record the rig campaign has every point.
int ResultIndex(const v1::LabCampaign& c, const v1::LabAttempt* a, int k) {
  int i = k;
  if (a != nullptr) {
    if (k < 0 || k >= a->points_size()) return -1;
    i = a->points(k);
  }
  if (c.point_indices_size() == 0) return i;
  if (i < 0 || i >= c.point_indices_size()) return -1;
  return c.point_indices(i);
}

// The points `indices` of `spec`, each with the seed it has there: any rig running them gives the
// numbers one rig running all of `spec` would.
template <typename Indices>
v1::CampaignSpec SpecOfPoints(const v1::CampaignSpec& spec, const Indices& indices) {
  v1::CampaignSpec part = spec;
  part.clear_points();
  for (const int i : indices) {
    v1::TestPoint* p = part.add_points();
    *p = spec.points(i);
    p->set_seed(PointSeed(spec, i));
  }
  return part;
}

// The spec attempt `a` submits: the campaign's, or only its points still to run.
v1::CampaignSpec AttemptSpec(const v1::CampaignSpec& spec, const v1::LabAttempt* a) {
  if (a == nullptr || a->points_size() == spec.points_size()) return spec;
  return SpecOfPoints(spec, a->points());
}

// What produced point `index` of `spec` on the rig that reported `info`.
v1::Provenance ProvenanceOf(const v1::RigInfo& info, const v1::CampaignSpec& spec, int index) {
  v1::Provenance p;
  p.set_rig_id(info.rig_id());
  p.set_version(info.version());
  p.set_backend(info.backend());
  p.set_geometry_digest(GeometryDigest(info.geometry()));
  const std::string& own = spec.points(index).device();
  p.set_device(!own.empty() ? own : !spec.device().empty() ? spec.device() : "bw-vg500");
  p.set_device_serial(info.device_serial());
  p.set_traceability(info.traceability());
  p.set_seed(PointSeed(spec, index));
  p.set_servo_rate_hz(info.servo_rate_hz());
  return p;
}

// The index in "points[N]" of a refusal (the further a rig got, the nearer it is); -1 without.
int RefusedPoint(const std::string& message) {
  const size_t at = message.find("points[");
  if (at == std::string::npos) return -1;
  return std::atoi(message.c_str() + at + 7);
}

// What labd knows of a rig's physics from its RigInfo: the twin's capabilities are the twin's
// own (rig/twin) on the geometry and servo rate it reports; another backend's from the info's
// envelope and devices (no turntable limit is reported: its swings are not admitted).
StatusOr<rig::RigCapabilities> CapabilitiesOf(const v1::RigInfo& info) {
  StatusOr<StewartGeometry> geometry = GeometryFromProto(info.geometry());
  if (!geometry.ok()) return geometry.status();
  rig::RigCapabilities c;
  if (info.backend() == "twin") {
    c = rig::TwinCapabilities(*geometry, info.servo_rate_hz());
    c.has_turntable = info.has_turntable();
    c.has_hexapod = !info.no_hexapod();
    c.envelope = rig::ClassicalEnvelope(*geometry);
  } else {
    c.kind = info.backend();
    c.geometry = *geometry;
    c.servo_rate_hz = info.servo_rate_hz();
    c.has_turntable = false;
    c.has_hexapod = !info.no_hexapod();
    for (const v1::EnvelopeSample& e : info.envelope()) {
      c.envelope.push_back({e.freq_hz(), DegToRad(e.max_cone_angle_deg()), EnvelopeLimit::kMotionRange});
    }
  }
  c.device_profiles.assign(info.device_profiles().begin(), info.device_profiles().end());
  return c;
}

rig::RigBounds BoundsOf(const v1::RigInfo& info) {
  rig::RigBounds b;
  b.servo_rate_hz = info.servo_rate_hz();
  b.max_tracking_error_m = info.safety().max_tracking_error_m();
  b.stroke_margin_m = info.safety().stroke_margin_m();
  b.max_point_duration_s = info.safety().max_point_duration_s();
  b.max_campaign_motion_s = info.safety().max_campaign_motion_s();
  return b;
}

Status CheckTags(const google::protobuf::RepeatedPtrField<std::string>& tags) {
  for (const std::string& t : tags) {
    if (t.empty() || t.size() > 64) return InvalidArgument("tags: each tag is 1 to 64 characters");
    for (const char ch : t) {
      if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.') {
        return InvalidArgument("tags: letters, digits, '-', '_' and '.' only, got " + QuoteForMessage(t));
      }
    }
  }
  return Status::Ok();
}

}  // namespace

StatusOr<std::unique_ptr<Lab>> Lab::Create(const v1::LabConfig& config, LabStore* store,
                                           const HeartbeatMonitor* heartbeats) {
  std::unique_ptr<Lab> lab(new Lab(config, store, heartbeats));
  for (const v1::LabRigEntry& entry : config.rigs()) {
    client::Connection connection;
    if (!entry.token_file().empty()) {
      StatusOr<std::string> token = ReadTextFile(entry.token_file());
      if (!token.ok()) return InvalidArgument("rigs[" + entry.id() + "].token_file: " + token.status().message());
      std::string t = *token;
      while (!t.empty() && (t.back() == '\n' || t.back() == '\r' || t.back() == ' ')) t.pop_back();
      connection.token = t;
    }
    if (!entry.ca_file().empty()) {
      StatusOr<std::string> ca = ReadTextFile(entry.ca_file());
      if (!ca.ok()) return InvalidArgument("rigs[" + entry.id() + "].ca_file: " + ca.status().message());
      connection.ca_pem = *ca;
    }
    auto state = std::make_unique<RigState>();
    state->entry = entry;
    // Polls answer at once or the rig counts as silent; a submission may plan for a while.
    state->client = std::make_unique<client::RigClient>(entry.endpoint(), connection,
                                                        std::chrono::seconds(5));
    lab->rigs_.push_back(std::move(state));
  }
  return lab;
}

Lab::~Lab() { Stop(); }

Status Lab::Start() {
  StatusOr<std::vector<LabCampaignRow>> rows = store_->LoadAll();
  if (!rows.ok()) return rows.status();
  StatusOr<std::map<std::string, std::pair<std::string, std::string>>> states = store_->RigStates();
  if (!states.ok()) return states.status();
  for (auto& rig : rigs_) {
    if (const auto it = states->find(rig->entry.id()); it != states->end()) {
      rig->admin_state = it->second.first;
      rig->admin_reason = it->second.second;
    }
    StatusOr<std::vector<HealthCheckRow>> checks = store_->HealthChecks(rig->entry.id());
    if (!checks.ok()) return checks.status();
    for (const HealthCheckRow& c : *checks) {
      if (c.passed) rig->chart.push_back(c.values);
      rig->last_check = c;
      rig->checked = true;
      rig->health_ok = c.passed;
    }
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = MonotonicS();
    for (LabCampaignRow& row : *rows) {
      Entry e;
      e.row = std::move(row);
      e.queued_since_s = now;
      const std::string id = e.row.campaign.campaign_id();
      if (e.row.campaign.state() == v1::CAMPAIGN_STATE_RUNNING) {
        for (auto& rig : rigs_) {
          if (rig->entry.id() == e.row.campaign.rig_id()) rig->lab_campaign = id;
        }
      }
      if (!e.row.campaign.health_check_for().empty() && !Terminal(e.row.campaign.state())) {
        for (auto& rig : rigs_) {
          if (rig->entry.id() == e.row.campaign.health_check_for()) rig->check_campaign = id;
        }
      }
      order_.push_back(id);
      campaigns_.emplace(id, std::move(e));
    }
  }
  for (size_t i = 0; i < rigs_.size(); ++i) threads_.emplace_back([this, i] { PollLoop(i); });
  threads_.emplace_back([this] { DispatchLoop(); });
  return Status::Ok();
}

void Lab::Stop() {
  if (stopping_.exchange(true)) return;
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

void Lab::PollLoop(size_t index) {
  RigState& rig = *rigs_[index];
  const auto interval = std::chrono::duration<double>(config_.poll_interval_s());
  while (!stopping_) {
    StatusOr<v1::RigInfo> info = rig.client->Info();
    std::optional<rig::RigCapabilities> capabilities;
    bool need_capabilities = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      need_capabilities = !rig.capabilities.has_value();
    }
    std::string error;
    const bool wrong_rig = info.ok() && info->rig_id() != rig.entry.id();
    if (wrong_rig) {
      error = "the rig at " + rig.entry.endpoint() + " is " + QuoteForMessage(info->rig_id()) +
              ", not " + QuoteForMessage(rig.entry.id());
    } else if (info.ok() && need_capabilities) {
      StatusOr<rig::RigCapabilities> c = CapabilitiesOf(*info);
      if (c.ok()) {
        capabilities = *std::move(c);
      } else {
        error = "its capabilities do not parse: " + c.status().message();
      }
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      rig.wrong_rig = wrong_rig;
      if (!info.ok()) {
        rig.error = info.status().message();
      } else if (!error.empty()) {
        rig.error = error;
      } else {
        rig.info = *info;
        rig.bounds = BoundsOf(*info);
        if (capabilities) rig.capabilities = std::move(capabilities);
        rig.last_ok_s = MonotonicS();
        rig.error.clear();
      }
    }
    wake_.notify_all();
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, interval, [this] { return stopping_.load(); });
  }
}

bool Lab::Reachable(const RigState& rig, double now) const {
  return rig.info.has_value() && rig.last_ok_s >= 0.0 && now - rig.last_ok_s <= config_.rig_timeout_s();
}

std::optional<Heartbeat> Lab::HeartbeatOf(const RigState& rig, double now) const {
  if (heartbeats_ == nullptr) return std::nullopt;
  std::optional<Heartbeat> h = heartbeats_->Last(rig.entry.id());
  if (!h || now - h->received_s > config_.rig_timeout_s()) return std::nullopt;
  return h;
}

bool Lab::Alive(const RigState& rig, double now) const {
  return Reachable(rig, now) || (rig.info.has_value() && HeartbeatOf(rig, now).has_value());
}

std::string Lab::StateOf(const RigState& rig, double now) const {
  if (!Alive(rig, now)) return "unreachable";
  // Beating but its gRPC silent: what its heartbeat says, nothing is dispatched to it meanwhile.
  if (!Reachable(rig, now)) {
    const std::optional<Heartbeat> h = HeartbeatOf(rig, now);
    return h->faults > 0 ? "fault" : h->state;
  }
  if (!rig.info->fault().empty()) return "fault";
  if (!rig.info->running_campaign_id().empty() || !rig.lab_campaign.empty()) return "running";
  return "idle";
}

v1::LabRig Lab::PublicRig(const RigState& rig, double now) const {
  v1::LabRig r;
  r.set_rig_id(rig.entry.id());
  r.set_endpoint(rig.entry.endpoint());
  for (const std::string& t : rig.entry.tags()) r.add_tags(t);
  r.set_state(StateOf(rig, now));
  r.set_campaign_id(rig.lab_campaign);
  r.set_last_seen_s(rig.last_ok_s < 0.0 ? -1.0 : now - rig.last_ok_s);
  r.set_error(rig.error);
  if (heartbeats_ != nullptr) {
    const std::optional<Heartbeat> h = heartbeats_->Last(rig.entry.id());
    r.set_heartbeat_age_s(h ? now - h->received_s : -1.0);
    r.set_heartbeats(h ? static_cast<int64_t>(h->count) : 0);
    if (h && !Reachable(rig, now) && now - h->received_s <= config_.rig_timeout_s()) {
      r.set_error(rig.error + (rig.error.empty() ? "" : " ") + "(its DDS heartbeat is live)");
    }
  } else {
    r.set_heartbeat_age_s(-1.0);
  }
  r.set_admin_state(rig.admin_state);
  r.set_admin_reason(rig.admin_reason);
  if (rig.reservation_active) {
    r.set_reserved_by(rig.reserved_by);
    r.set_reservation_id(rig.reservation_id);
  }
  r.set_running_point_index(-1);
  if (rig.info) {
    if (!rig.info->running_campaign_id().empty()) r.set_running_point_index(rig.info->running_point_index());
    r.set_kind(rig.info->backend());
    r.set_device_serial(rig.info->device_serial());
    for (const std::string& d : rig.info->device_profiles()) r.add_device(d);
    r.set_version(rig.info->version());
    r.set_servo_rate_hz(rig.info->servo_rate_hz());
    r.set_has_turntable(rig.info->has_turntable());
    r.set_has_hexapod(!rig.info->no_hexapod());
  }
  // Health: maintenance or retired as the staff set it; unknown until the rig has answered with
  // its capabilities; bad with a latched fault or a rig that is not the one configured; good.
  if (rig.checked) {
    r.set_last_check_unix_s(rig.last_check.unix_s);
    r.set_last_check_passed(rig.last_check.passed);
    // Roll / pitch; "-" for an axis the check did not measure; no negative zeros.
    const auto reading = [](double v, int digits) {
      if (std::isnan(v)) return std::string("-");
      char cell[32];
      std::snprintf(cell, sizeof cell, "%.*f", digits, v == 0.0 ? 0.0 : v);
      std::string out = cell;
      if (out.find_first_not_of("-0.") == std::string::npos && out[0] == '-') out.erase(0, 1);
      return out;
    };
    const std::array<double, 4>& v = rig.last_check.values;
    r.set_last_check("S " + reading(v[0], 6) + " / " + reading(v[1], 6) + " dB, phase " + reading(v[2], 5) +
                     " / " + reading(v[3], 5) + " deg" + (rig.last_check.note.empty() ? "" : ": ") +
                     rig.last_check.note);
  }
  const bool checks = !config_.health_check().disabled();
  if (rig.admin_state == "maintenance" || rig.admin_state == "retired") {
    r.set_health(rig.admin_state);
  } else if (rig.wrong_rig) {
    r.set_health("bad");  // the rig at the endpoint is not the one configured
  } else if (checks && rig.checked && !rig.health_ok) {
    r.set_health("bad");
  } else if (checks && !rig.checked) {
    r.set_health("unknown");
  } else if (!rig.info || !rig.capabilities) {
    r.set_health("unknown");
  } else {
    r.set_health(rig.info->fault().empty() ? "good" : "bad");
  }
  return r;
}

std::vector<v1::LabRig> Lab::Rigs() {
  std::lock_guard<std::mutex> lock(mutex_);
  const double now = MonotonicS();
  std::vector<v1::LabRig> out;
  for (const auto& rig : rigs_) out.push_back(PublicRig(*rig, now));
  return out;
}

bool Lab::Dispatchable(const RigState& rig, double now) const {
  return Reachable(rig, now) && rig.capabilities && rig.info->fault().empty() &&
         rig.info->storage_error().empty() && rig.admin_state == "active" &&
         rig.reservation_id.empty();
}

v1::CampaignSpec Lab::CheckSpecFor(const RigState& rig) const {
  const v1::LabHealthCheck& h = config_.health_check();
  for (const std::string& tag : rig.entry.tags()) {
    const auto it = h.spec_by_tag().find(tag);
    if (it != h.spec_by_tag().end()) return it->second;
  }
  if (!rig.info || !rig.info->no_hexapod()) return h.spec();
  // A turntable rig without a check of its own: the default check's points as roll swings of
  // the same frequency and amplitude.
  v1::CampaignSpec swings = h.spec();
  for (v1::TestPoint& p : *swings.mutable_points()) {
    if (p.motion() == v1::MOTION_TURNTABLE) continue;
    if (p.motion() == v1::MOTION_DUAL) p.set_freq_hz(p.freq_x_hz());
    p.set_motion(v1::MOTION_TURNTABLE);
    p.set_axis(v1::SWING_AXIS_ROLL);
    p.clear_freq_x_hz();
    p.clear_freq_y_hz();
    p.clear_deflection();
  }
  return swings;
}

void Lab::ScheduleCheck(RigState* rig, double now) {
  const v1::LabHealthCheck& h = config_.health_check();
  if (h.disabled() || !rig->check_campaign.empty() || !Reachable(*rig, now) || !rig->capabilities) return;
  const bool fault = !rig->info->fault().empty();
  const bool cleared = rig->had_fault && !fault;
  rig->had_fault = fault;
  if (fault) return;
  const bool returned = rig->lost;
  rig->lost = false;
  const std::string asked = rig->check_asked_by;
  rig->check_asked_by.clear();
  const bool due = !rig->checked || cleared || returned || !asked.empty() ||
                   (h.interval_s() > 0.0 && UnixS() - rig->last_check.unix_s >= h.interval_s());
  if (!due) return;
  Entry e;
  e.row.spec = CheckSpecFor(*rig);
  v1::LabCampaign& c = e.row.campaign;
  c.set_campaign_id(NewCampaignId().replace(0, 3, "chk"));
  c.set_state(v1::CAMPAIGN_STATE_QUEUED);
  c.set_name("health check of " + rig->entry.id());
  c.set_priority(1000);  // outranks every campaign
  c.set_submitter("labd");
  c.add_capable_rigs(rig->entry.id());
  c.set_points(e.row.spec.points_size());
  c.set_created_unix_s(UnixS());
  c.set_health_check_for(rig->entry.id());
  c.add_history(!asked.empty() ? "asked for by " + asked : !rig->checked ? "first seen"
                : cleared ? "a latched fault was cleared"
                : returned ? "it answers again after it was unreachable" : "scheduled");
  std::string existing;
  if (!store_->Insert(&e.row, &existing).ok()) return;
  e.queued_since_s = now;
  rig->check_campaign = c.campaign_id();
  spdlog::info("health check {} of {} queued ({})", c.campaign_id(), rig->entry.id(), c.history(0));
  order_.push_back(c.campaign_id());
  campaigns_.emplace(c.campaign_id(), std::move(e));
}

std::vector<v1::ControlLimit> Lab::ControlLimits(const std::vector<std::array<double, 4>>& chart) const {
  // The control chart: 3 standard deviations of the passed checks (at least 1 % of the limit)
  // around their mean, once there are enough of them.
  const v1::LabHealthCheck& h = config_.health_check();
  const double limits[4] = {h.max_abs_sensitivity_db(), h.max_abs_sensitivity_db(),
                            h.max_abs_phase_deg(), h.max_abs_phase_deg()};
  const char* names[4] = {"S roll", "S pitch", "phase roll", "phase pitch"};
  std::vector<v1::ControlLimit> out;
  for (size_t i = 0; i < 4; ++i) {
    v1::ControlLimit& l = out.emplace_back();
    l.set_quantity(names[i]);
    l.set_spec_limit(limits[i]);
    // The checks that measured the quantity (NaN: not measured).
    std::vector<double> x;
    for (const auto& v : chart) {
      if (!std::isnan(v[i])) x.push_back(v[i]);
    }
    l.set_passed_checks(static_cast<int>(x.size()));
    if (static_cast<int>(x.size()) < h.control_min_checks()) continue;
    double mean = 0.0, var = 0.0;
    for (const double v : x) mean += v;
    mean /= static_cast<double>(x.size());
    for (const double v : x) var += (v - mean) * (v - mean);
    const double sigma = std::max(std::sqrt(var / static_cast<double>(x.size() - 1)), 0.01 * limits[i]);
    l.set_mean(mean);
    l.set_half_width(3.0 * sigma);
  }
  return out;
}

void Lab::Judge(RigState* rig, bool ran, const std::string& why, const std::array<double, 4>& values) {
  HealthCheckRow row;
  row.rig_id = rig->entry.id();
  row.unix_s = UnixS();
  row.values = values;
  row.passed = ran;
  row.note = why;
  const std::vector<v1::ControlLimit> limits = ControlLimits(rig->chart);
  if (ran && std::all_of(values.begin(), values.end(), [](double v) { return std::isnan(v); })) {
    row.passed = false;
    row.note = "the check measured nothing (no axis statistics)";
  }
  for (size_t i = 0; ran && i < 4; ++i) {
    const v1::ControlLimit& l = limits[i];
    if (std::isnan(values[i])) continue;  // not measured by this check
    if (!(std::fabs(values[i]) <= l.spec_limit())) {
      row.passed = false;
      row.note = l.quantity() + " " + FormatNumber(values[i]) + " is beyond the limit " + FormatNumber(l.spec_limit());
      break;
    }
    if (l.half_width() > 0.0 && std::fabs(values[i] - l.mean()) > l.half_width()) {
      row.passed = false;
      row.note = l.quantity() + " " + FormatNumber(values[i]) + " is outside the control limits " +
                 FormatNumber(l.mean()) + " +- " + FormatNumber(l.half_width());
      break;
    }
  }
  if (row.passed) rig->chart.push_back(values);
  (void)store_->PutHealthCheck(row);
  rig->last_check = row;
  rig->checked = true;
  rig->health_ok = row.passed;
  rig->check_campaign.clear();
  spdlog::log(row.passed ? spdlog::level::info : spdlog::level::warn, "health check of {} {}{}{}",
              rig->entry.id(), row.passed ? "passed" : "FAILED", row.note.empty() ? "" : ": ", row.note);
}

StatusOr<v1::ListHealthChecksResponse> Lab::HealthChecks(const std::string& rig_id) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const bool known = std::any_of(rigs_.begin(), rigs_.end(), [&](const auto& r) { return r->entry.id() == rig_id; });
    if (!known) return NotFound("no rig " + QuoteForMessage(rig_id) + " in the lab");
  }
  StatusOr<std::vector<HealthCheckRow>> rows = store_->HealthChecks(rig_id);
  if (!rows.ok()) return rows.status();
  v1::ListHealthChecksResponse out;
  out.set_rig_id(rig_id);
  std::vector<std::array<double, 4>> chart;
  for (const HealthCheckRow& row : *rows) {
    v1::HealthCheck* c = out.add_checks();
    c->set_unix_s(row.unix_s);
    c->set_passed(row.passed);
    c->set_sensitivity_roll_db(row.values[0]);
    c->set_sensitivity_pitch_db(row.values[1]);
    c->set_phase_roll_deg(row.values[2]);
    c->set_phase_pitch_deg(row.values[3]);
    c->set_note(row.note);
    if (row.passed) chart.push_back(row.values);
  }
  for (v1::ControlLimit& l : ControlLimits(chart)) *out.add_limits() = std::move(l);
  return out;
}

StatusOr<v1::LabRig> Lab::CheckRig(const std::string& rig_id, const std::string& caller) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& rig : rigs_) {
    if (rig->entry.id() != rig_id) continue;
    if (config_.health_check().disabled()) return FailedPrecondition("health checks are disabled in the lab's configuration");
    if (rig->admin_state == "retired") return FailedPrecondition("rig " + rig_id + " is retired");
    const double now = MonotonicS();
    if (!Reachable(*rig, now)) return FailedPrecondition("rig " + rig_id + " is unreachable: " + rig->error);
    if (!rig->info->fault().empty()) {
      return FailedPrecondition("rig " + rig_id + " has a latched fault (" + rig->info->fault() +
                                "): reset it on the rig first (conelab rig reset): a check follows");
    }
    if (!rig->check_campaign.empty()) {
      return FailedPrecondition("rig " + rig_id + " has a health check queued or running already (" +
                                rig->check_campaign + ")");
    }
    if (!rig->check_asked_by.empty()) {
      return FailedPrecondition("rig " + rig_id + " has a health check asked for already (by " +
                                rig->check_asked_by + "): it is queued on the next pass");
    }
    rig->check_asked_by = caller.empty() ? "an operator" : caller;
    wake_.notify_all();
    return PublicRig(*rig, now);
  }
  return NotFound("no rig " + QuoteForMessage(rig_id) + " in the lab");
}

StatusOr<v1::LabRig> Lab::SetRigState(const v1::SetRigStateRequest& request, v1::Role role) {
  const std::string& state = request.state();
  if (state != "active" && state != "drain" && state != "maintenance" && state != "retired") {
    return InvalidArgument("state must be active, drain, maintenance or retired, got " + QuoteForMessage(state));
  }
  if (request.reason().size() > 256) return InvalidArgument("reason is at most 256 characters");
  std::lock_guard<std::mutex> lock(mutex_);
  RigState* rig = nullptr;
  for (auto& r : rigs_) {
    if (r->entry.id() == request.rig_id()) rig = r.get();
  }
  if (rig == nullptr) return NotFound("no rig " + QuoteForMessage(request.rig_id()) + " in the lab");
  const bool ends_drain = state == "active" && rig->admin_state == "drain";
  if (role < v1::ROLE_ADMIN && state != "drain" && !ends_drain) {
    return PermissionDenied("setting a rig " + state + " needs the admin role (an operator may drain "
                            "a rig and end its drain)");
  }
  CONELAB_RETURN_IF_ERROR(store_->PutRigState(rig->entry.id(), state, request.reason()));
  rig->admin_state = state;
  rig->admin_reason = request.reason();
  wake_.notify_all();
  return PublicRig(*rig, MonotonicS());
}

Lab::RigState* Lab::FindReservation(const std::string& reservation_id) {
  for (auto& r : rigs_) {
    if (!reservation_id.empty() && r->reservation_id == reservation_id) return r.get();
  }
  return nullptr;
}

v1::Reservation Lab::PublicReservation(const RigState& rig, double now) const {
  v1::Reservation out;
  out.set_reservation_id(rig.reservation_id);
  out.set_rig_id(rig.entry.id());
  out.set_holder(rig.reserved_by);
  out.set_lease_s(rig.reservation_lease_s);
  out.set_active(rig.reservation_active);
  out.set_expires_in_s(rig.reservation_active ? std::max(0.0, rig.reservation_expires_s - now) : 0.0);
  return out;
}

StatusOr<v1::Reservation> Lab::Reserve(const v1::ReserveRequest& request, const std::string& holder) {
  const double lease = request.lease_s() == 0.0 ? 60.0 : request.lease_s();
  if (!(std::isfinite(lease) && lease > 0.0 && lease <= 3600.0)) {
    return InvalidArgument("lease_s must be in (0, 3600], got " + FormatNumber(lease));
  }
  if (!(std::isfinite(request.timeout_s()) && request.timeout_s() >= 0.0 && request.timeout_s() <= 600.0)) {
    return InvalidArgument("timeout_s must be in [0, 600], got " + FormatNumber(request.timeout_s()));
  }
  CONELAB_RETURN_IF_ERROR(CheckTags(request.tags()));
  const double deadline = MonotonicS() + request.timeout_s();
  std::unique_lock<std::mutex> lock(mutex_);
  std::string id;
  while (true) {
    const double now = MonotonicS();
    std::vector<RigState*> candidates;
    for (auto& r : rigs_) {
      const bool named = request.rig_id().empty() || r->entry.id() == request.rig_id();
      const bool tagged = std::all_of(request.tags().begin(), request.tags().end(), [&](const std::string& t) {
        return std::find(r->entry.tags().begin(), r->entry.tags().end(), t) != r->entry.tags().end();
      });
      if (named && tagged) candidates.push_back(r.get());
    }
    if (candidates.empty()) {
      return NotFound(request.rig_id().empty() ? "no rig carries every tag asked for"
                                               : "no rig " + QuoteForMessage(request.rig_id()) + " in the lab");
    }
    if (std::all_of(candidates.begin(), candidates.end(), [](const RigState* r) { return r->admin_state != "active"; })) {
      std::string states;
      for (const RigState* r : candidates) states += (states.empty() ? "" : ", ") + r->entry.id() + " is " + r->admin_state;
      return FailedPrecondition("no rig to reserve: " + states + " (lab health RIG --set active puts one back)");
    }
    for (RigState* r : candidates) {
      // Free: reachable, not taken out by the staff, not reserved (or claimed by this call), and
      // running nothing.
      const bool ours = !id.empty() && r->reservation_id == id;
      if (!Reachable(*r, now) || r->admin_state != "active" || (!r->reservation_id.empty() && !ours)) continue;
      if (!r->lab_campaign.empty() || !r->info->running_campaign_id().empty() || r->info->queued() > 0) {
        // A named rig that is busy is claimed now: the queue gives it nothing new meanwhile.
        if (!request.rig_id().empty() && r->reservation_id.empty()) {
          id = NewCampaignId().replace(0, 3, "rsv");
          r->reservation_id = id;
          r->reserved_by = holder;
          r->reservation_active = false;
          r->reservation_lease_s = lease;
        }
        continue;
      }
      if (id.empty()) id = NewCampaignId().replace(0, 3, "rsv");
      r->reservation_id = id;
      r->reserved_by = holder;
      r->reservation_active = true;
      r->reservation_lease_s = lease;
      r->reservation_expires_s = now + lease;
      return PublicReservation(*r, now);
    }
    if (now >= deadline || stopping_) {
      if (RigState* claimed = FindReservation(id)) {
        claimed->reservation_id.clear();
        claimed->reserved_by.clear();
      }
      return ResourceExhausted("no free rig within " + FormatNumber(request.timeout_s()) + " s (each candidate is "
                               "busy, reserved, unreachable or out of service); try a longer --timeout");
    }
    wake_.wait_for(lock, std::chrono::milliseconds(100));
  }
}

StatusOr<v1::Reservation> Lab::Renew(const std::string& reservation_id, const std::string& caller,
                                     bool admin) {
  std::lock_guard<std::mutex> lock(mutex_);
  RigState* rig = FindReservation(reservation_id);
  if (rig == nullptr || !rig->reservation_active) {
    return NotFound("no active reservation " + QuoteForMessage(reservation_id) + " (released or lapsed)");
  }
  if (!admin && rig->reserved_by != caller) return PermissionDenied("reservation " + reservation_id + " is " + rig->reserved_by + "'s");
  const double now = MonotonicS();
  rig->reservation_expires_s = now + rig->reservation_lease_s;
  return PublicReservation(*rig, now);
}

StatusOr<v1::Reservation> Lab::Release(const std::string& reservation_id, const std::string& caller,
                                       bool admin) {
  std::lock_guard<std::mutex> lock(mutex_);
  RigState* rig = FindReservation(reservation_id);
  if (rig == nullptr) return NotFound("no reservation " + QuoteForMessage(reservation_id) + " (released or lapsed)");
  if (!admin && rig->reserved_by != caller) return PermissionDenied("reservation " + reservation_id + " is " + rig->reserved_by + "'s");
  v1::Reservation out = PublicReservation(*rig, MonotonicS());
  out.set_active(false);
  out.set_expires_in_s(0.0);
  rig->reservation_id.clear();
  rig->reserved_by.clear();
  rig->reservation_active = false;
  wake_.notify_all();
  return out;
}

std::vector<std::string> Lab::SameDeviceRigs(const std::vector<std::string>& rigs) {
  std::map<std::string, std::vector<std::string>> by_serial;
  std::vector<std::string> order;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const std::string& id : rigs) {
      std::string serial;
      for (const auto& rig : rigs_) {
        if (rig->entry.id() == id && rig->info) serial = rig->info->device_serial();
      }
      if (by_serial.find(serial) == by_serial.end()) order.push_back(serial);
      by_serial[serial].push_back(id);
    }
  }
  std::vector<std::string> best;
  for (const std::string& serial : order) {
    if (by_serial[serial].size() > best.size()) best = by_serial[serial];
  }
  return best;
}

StatusOr<v1::SubmitLabCampaignResponse> Lab::Submit(const v1::SubmitLabCampaignRequest& request,
                                                    const std::string& submitter) {
  // The campaign as it will run: the preset or spec with the overrides, as `conelab sweep`
  // applies them (the same spec gives the same numbers on any twin).
  v1::CampaignSpec spec;
  switch (request.source_case()) {
    case v1::SubmitLabCampaignRequest::kSpec:
      spec = request.spec();
      break;
    case v1::SubmitLabCampaignRequest::kPreset: {
      StatusOr<v1::CampaignSpec> preset = PresetCampaign(request.preset());
      if (!preset.ok()) return InvalidArgument("preset: " + preset.status().message());
      spec = *std::move(preset);
      break;
    }
    default:
      return InvalidArgument("give a spec or a preset");
  }
  CampaignOverrides overrides;
  overrides.replicates = request.replicates();
  overrides.freqs_hz.assign(request.freqs_hz().begin(), request.freqs_hz().end());
  overrides.device = request.device();
  if (request.seed() != 0) overrides.seed = request.seed();
  CONELAB_RETURN_IF_ERROR(ApplyOverrides(overrides, &spec));
  // The request's priority, else the spec's (a campaign file's), else 50.
  const int priority = request.has_priority() ? request.priority() : spec.priority() != 0 ? spec.priority() : 50;
  if (priority < 0 || priority > 100) {
    return InvalidArgument("priority must be in [0, 100], got " + std::to_string(priority));
  }
  CONELAB_RETURN_IF_ERROR(CheckTags(request.tags()));
  if (!v1::Pacing_IsValid(request.pacing())) return InvalidArgument("pacing: unknown value");
  if (!v1::RigLossPolicy_IsValid(request.on_rig_loss())) return InvalidArgument("on_rig_loss: unknown value");
  if (request.request_id().size() > 128) return InvalidArgument("request_id is at most 128 characters");
  if (request.device_serial().size() > 64) return InvalidArgument("device_serial is at most 64 characters");

  // Admission: each rig that carries the tags plans the campaign as it would itself.
  struct Candidate {
    std::string id;
    rig::RigCapabilities capabilities;
    rig::RigBounds bounds;
  };
  std::vector<Candidate> candidates;
  size_t known = 0;
  std::string serials;  // of the tagged rigs without the requested device
  std::string retired;  // the rigs left out as retired
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& rig : rigs_) {
      if (!rig->capabilities) continue;
      ++known;
      if (rig->admin_state == "retired") {  // never runs anything again
        retired += (retired.empty() ? "" : ", ") + rig->entry.id();
        continue;
      }
      const bool tagged = std::all_of(request.tags().begin(), request.tags().end(), [&](const std::string& t) {
        return std::find(rig->entry.tags().begin(), rig->entry.tags().end(), t) != rig->entry.tags().end();
      });
      const bool mounted = request.device_serial().empty() ||
                           rig->info->device_serial() == request.device_serial();
      if (tagged && mounted) candidates.push_back({rig->entry.id(), *rig->capabilities, rig->bounds});
      if (tagged && !mounted) serials += (serials.empty() ? "" : ", ") + rig->entry.id() + ": " + rig->info->device_serial();
    }
  }
  if (known == 0) {
    return FailedPrecondition("no rig has reported its capabilities to the lab yet (" +
                              std::to_string(rigs_.size()) + " configured); try again shortly");
  }
  if (candidates.empty() && !retired.empty() && serials.empty()) {
    return FailedPrecondition("no rig of the lab in service can take it: " + retired + " retired");
  }
  if (candidates.empty() && !serials.empty()) {
    return InvalidArgument("device_serial: no rig" + std::string(request.tags().empty() ? "" : " with those tags") +
                           " has the inclinometer " + QuoteForMessage(request.device_serial()) +
                           " mounted (" + serials + ")");
  }
  if (candidates.empty()) {
    std::string tags;
    for (const std::string& t : request.tags()) tags += (tags.empty() ? "" : ",") + t;
    return InvalidArgument("tags: no rig carries every tag of " + QuoteForMessage(tags));
  }
  std::vector<std::string> capable;
  std::vector<std::pair<int, std::string>> refusals;
  std::set<std::string> reasons;  // the refusals' messages without the rig: one when the spec is at fault
  double motion_s = 0.0;
  int points = 0, replicates = 1;
  std::vector<double> point_motion_s;
  for (const Candidate& c : candidates) {
    StatusOr<rig::Campaign> planned = PlanCampaign(spec, c.capabilities, c.bounds);
    if (planned.ok()) {
      capable.push_back(c.id);
      motion_s = planned->motion_s;
      points = static_cast<int>(planned->points.size());
      replicates = planned->replicates;
      point_motion_s.clear();
      for (const rig::PlannedPoint& p : planned->points) {
        point_motion_s.push_back(rig::TimelineOf(p.point).total_s * planned->replicates);
      }
    } else {
      refusals.emplace_back(RefusedPoint(planned.status().message()),
                            c.id + ": " + planned.status().message());
      // A rig's limit (the envelope: OUT_OF_RANGE) is the rig's, named with it.
      reasons.insert(planned.status().code() == StatusCode::kInvalidArgument ? planned.status().message()
                                                                          : c.id + ": " + planned.status().message());
    }
  }
  // No rig runs it all: a campaign whose points need different rigs (cones on a hexapod, swings
  // on a turntable rig: a comparison) is split into parts by the rigs that can run each point.
  struct Group {
    std::vector<std::string> rigs;
    std::vector<int> points;
  };
  std::vector<Group> groups;
  if (capable.empty() && candidates.size() > 1 && spec.points_size() > 1) {
    std::map<std::vector<std::string>, std::vector<int>> by_rigs;
    point_motion_s.assign(static_cast<size_t>(spec.points_size()), 0.0);
    motion_s = 0.0;
    bool every = true;
    for (int i = 0; i < spec.points_size() && every; ++i) {
      const v1::CampaignSpec single = SpecOfPoints(spec, std::vector<int>{i});
      std::vector<std::string> rigs;
      for (const Candidate& c : candidates) {
        StatusOr<rig::Campaign> planned = PlanCampaign(single, c.capabilities, c.bounds);
        if (!planned.ok()) continue;
        rigs.push_back(c.id);
        replicates = planned->replicates;
        point_motion_s[static_cast<size_t>(i)] = rig::TimelineOf(planned->points[0].point).total_s * replicates;
      }
      every = !rigs.empty();
      motion_s += point_motion_s[static_cast<size_t>(i)];
      by_rigs[rigs].push_back(i);
    }
    if (every) {
      points = spec.points_size();
      for (auto& [rigs, indices] : by_rigs) {
        groups.push_back({rigs, indices});
        for (const std::string& r : rigs) {
          if (std::find(capable.begin(), capable.end(), r) == capable.end()) capable.push_back(r);
        }
      }
      // In the lab's order of rigs.
      std::vector<std::string> ordered;
      for (const Candidate& c : candidates) {
        if (std::find(capable.begin(), capable.end(), c.id) != capable.end()) ordered.push_back(c.id);
      }
      capable = ordered;
    }
  }
  if (capable.empty()) {
    // The nearest rig first: the one that got furthest through the points.
    std::stable_sort(refusals.begin(), refusals.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    // The same refusal from every rig (a field out of its range, not a rig's limit): said once,
    // as the planner says it (the CLI then names the spec file's line).
    if (reasons.size() == 1 && refusals.size() == candidates.size() && candidates.size() > 1) {
      return InvalidArgument(*reasons.begin());
    }
    std::string message = "no rig of the lab can run it: " + refusals.front().second;
    for (size_t i = 1; i < refusals.size(); ++i) message += "; " + refusals[i].second;
    return InvalidArgument(message);
  }
  if (groups.empty()) {
    std::vector<int> all(static_cast<size_t>(points));
    for (int i = 0; i < points; ++i) all[static_cast<size_t>(i)] = i;
    groups.push_back({capable, all});
  }

  // Sharding (per part): one shard per capable rig (at most one per point), points assigned to
  // the shard with the least planned motion so far, the longest first; each point keeps its
  // seed. With fewer points than rigs, each point's replicates are split into blocks instead
  // (about one shard per rig), each replicate keeping its seed.
  struct Shard {
    std::vector<int> points;
    int first_replicate = 0;
    int replicates = 0;  // a block of one point's replicates; 0: every replicate
    std::vector<std::string> rigs;
  };
  std::vector<Shard> shards;
  for (const Group& g : groups) {
    const size_t rigs_n = g.rigs.size(), points_n = g.points.size();
    // A point's replicates are pooled into one mean: split only over rigs with the same
    // inclinometer mounted (the largest such set), never over two items.
    const std::vector<std::string> pool = SameDeviceRigs(g.rigs);
    const size_t pool_n = pool.size();
    if (request.shard() && pool_n > 1 && points_n < pool_n && replicates > 1) {
      const int blocks = std::min(replicates, static_cast<int>((pool_n + points_n - 1) / points_n));
      for (const int i : g.points) {
        for (int b = 0; b < blocks; ++b) {
          const int first = replicates * b / blocks, next = replicates * (b + 1) / blocks;
          shards.push_back({{i}, first, next - first, pool});
        }
      }
      spec.set_replicates(replicates);  // explicit: the merge needs the whole count
    } else if (request.shard() && points_n > 1 && rigs_n > 1) {
      const size_t count = std::min(rigs_n, points_n);
      std::vector<Shard> part(count, Shard{{}, 0, 0, g.rigs});
      std::vector<double> load(count, 0.0);
      std::vector<int> by_time = g.points;
      std::stable_sort(by_time.begin(), by_time.end(), [&](int x, int y) {
        return point_motion_s[static_cast<size_t>(x)] > point_motion_s[static_cast<size_t>(y)];
      });
      for (const int i : by_time) {
        const size_t k = static_cast<size_t>(std::min_element(load.begin(), load.end()) - load.begin());
        part[k].points.push_back(i);
        load[k] += point_motion_s[static_cast<size_t>(i)];
      }
      for (Shard& sh : part) {
        std::sort(sh.points.begin(), sh.points.end());
        shards.push_back(std::move(sh));
      }
    } else {
      shards.push_back({g.points, 0, 0, g.rigs});
    }
  }
  // One part, unsplit: the campaign runs as itself.
  if (shards.size() == 1 && shards[0].replicates == 0) shards.clear();

  auto make = [&](const v1::CampaignSpec& run_spec, const std::string& name,
                  const std::vector<std::string>& rigs) {
    Entry e;
    e.row.spec = run_spec;
    e.row.pacing = request.pacing();
    e.row.tags.assign(request.tags().begin(), request.tags().end());
    v1::LabCampaign& c = e.row.campaign;
    c.set_campaign_id(NewCampaignId());
    c.set_state(v1::CAMPAIGN_STATE_QUEUED);
    c.set_name(name);
    c.set_priority(priority);
    c.set_submitter(submitter);
    c.set_on_rig_loss(request.on_rig_loss() == v1::RIG_LOSS_POLICY_UNSPECIFIED ? v1::RIG_LOSS_POLICY_REQUEUE
                                                                              : request.on_rig_loss());
    for (const std::string& id : rigs) c.add_capable_rigs(id);
    c.set_points(run_spec.points_size());
    c.set_created_unix_s(UnixS());
    return e;
  };
  Entry parent = make(spec, spec.name(), capable);
  parent.row.request_id = request.request_id();
  parent.row.campaign.set_motion_s(motion_s);
  std::vector<Entry> children;
  for (size_t k = 0; k < shards.size(); ++k) {
    const Shard& shard = shards[k];
    v1::CampaignSpec part = SpecOfPoints(spec, shard.points);
    double part_motion_s = 0.0;
    for (size_t j = 0; j < shard.points.size(); ++j) {
      const double point_s = point_motion_s[static_cast<size_t>(shard.points[j])];
      if (shard.replicates > 0) {
        v1::TestPoint* p = part.mutable_points(static_cast<int>(j));
        p->set_first_replicate(p->first_replicate() + shard.first_replicate);
        part_motion_s += point_s * shard.replicates / replicates;
      } else {
        part_motion_s += point_s;
      }
    }
    if (shard.replicates > 0) part.set_replicates(shard.replicates);
    part.set_name(spec.name() + " [shard " + std::to_string(k + 1) + "/" + std::to_string(shards.size()) + "]");
    Entry child = make(part, part.name(), shard.rigs);
    child.row.campaign.set_parent_campaign_id(parent.row.campaign.campaign_id());
    for (const int i : shard.points) child.row.campaign.add_point_indices(i);
    if (shard.replicates > 0) {
      child.row.campaign.set_replicate_shard(true);
      child.row.campaign.set_first_replicate(shard.first_replicate);
    }
    child.row.campaign.set_motion_s(part_motion_s);
    parent.row.campaign.add_shards(child.row.campaign.campaign_id());
    children.push_back(std::move(child));
  }
  std::string existing;
  const Status inserted = store_->Insert(&parent.row, &existing);
  if (inserted.ok()) {
    for (Entry& child : children) CONELAB_RETURN_IF_ERROR(store_->Insert(&child.row, &existing));
  }
  std::lock_guard<std::mutex> lock(mutex_);
  v1::SubmitLabCampaignResponse response;
  if (inserted.code() == StatusCode::kAlreadyExists) {
    const auto it = campaigns_.find(existing);
    if (it != campaigns_.end() && (it->second.row.spec.SerializeAsString() != spec.SerializeAsString() ||
                                   it->second.row.pacing != request.pacing())) {
      return AlreadyExists("request_id " + QuoteForMessage(request.request_id()) +
                           " was used for another campaign (" + existing + "); give a new one");
    }
    response.set_campaign_id(existing);
    response.set_created(false);
    if (it != campaigns_.end()) {
      for (const std::string& id : it->second.row.campaign.capable_rigs()) response.add_rigs(id);
    }
    response.set_queue_position(std::max(0, QueuePosition(existing)));
    return response;
  }
  CONELAB_RETURN_IF_ERROR(inserted);
  const double now = MonotonicS();
  const std::string id = parent.row.campaign.campaign_id();
  std::string rig_list;
  for (const std::string& rig : capable) rig_list += (rig_list.empty() ? "" : ",") + rig;
  spdlog::info("campaign {} queued by {} for rigs [{}]{}", id, parent.row.campaign.submitter(), rig_list,
               children.empty() ? "" : " in " + std::to_string(children.size()) + " shards");
  for (Entry* e : {&parent}) {
    e->queued_since_s = now;
    order_.push_back(e->row.campaign.campaign_id());
    campaigns_.emplace(e->row.campaign.campaign_id(), std::move(*e));
  }
  for (Entry& child : children) {
    child.queued_since_s = now;
    order_.push_back(child.row.campaign.campaign_id());
    campaigns_.emplace(child.row.campaign.campaign_id(), std::move(child));
  }
  response.set_campaign_id(id);
  response.set_created(true);
  for (const std::string& rig : capable) response.add_rigs(rig);

  {
    // Admitted, but none of its rigs would take it now: say so (it waits for one).
    const double t = MonotonicS();
    std::string out_of_service;
    bool any = false;
    for (const auto& rig : rigs_) {
      if (std::find(capable.begin(), capable.end(), rig->entry.id()) == capable.end()) continue;
      const bool healthy = config_.health_check().disabled() || !rig->checked || rig->health_ok;
      if (Reachable(*rig, t) && rig->admin_state == "active" && healthy) {
        any = true;
      } else {
        out_of_service += (out_of_service.empty() ? "" : ", ") + rig->entry.id() + ": " +
                          (!Reachable(*rig, t) ? "unreachable" : rig->admin_state != "active" ? rig->admin_state
                                                                                           : "failed its health check");
      }
    }
    if (!any) response.set_warning("none of the rigs that can run it is in service now (" + out_of_service +
                                   "): it waits until one is");
  }
  if (groups.size() > 1) {
    for (const Group& g : groups) {
      v1::LabPart* part = response.add_parts();
      for (const std::string& r : g.rigs) part->add_rigs(r);
      for (const int i : g.points) part->add_points(i);
    }
  }
  response.set_queue_position(std::max(0, QueuePosition(id)));
  wake_.notify_all();
  return response;
}

std::map<std::string, int> Lab::Usage() const {
  // Each submitter's recent use of the lab: its campaigns running or started within the hour.
  const double hour_ago = UnixS() - 3600.0;
  std::map<std::string, int> used;
  for (const auto& [id, other] : campaigns_) {
    const v1::LabCampaign& c = other.row.campaign;
    if (c.state() == v1::CAMPAIGN_STATE_RUNNING ||
        (c.started_unix_s() > hour_ago && c.state() != v1::CAMPAIGN_STATE_QUEUED)) {
      ++used[c.submitter()];
    }
  }
  return used;
}

double Lab::Score(const Entry& e, double now, const std::map<std::string, int>& usage) const {
  const auto it = usage.find(e.row.campaign.submitter());
  return e.row.campaign.priority() + config_.aging_per_minute() * (now - e.queued_since_s) / 60.0 -
         config_.fair_share_penalty() * (it == usage.end() ? 0 : it->second);
}

int Lab::QueuePosition(const std::string& campaign_id) const {
  const auto it = campaigns_.find(campaign_id);
  if (it == campaigns_.end() || it->second.row.campaign.state() != v1::CAMPAIGN_STATE_QUEUED) return -1;
  const double now = MonotonicS();
  const std::map<std::string, int> usage = Usage();
  const double mine = Score(it->second, now, usage);
  int ahead = 0;
  for (const auto& [id, e] : campaigns_) {
    // A sharded campaign waits as its shards.
    if (id == campaign_id || e.row.campaign.state() != v1::CAMPAIGN_STATE_QUEUED || e.row.campaign.shards_size() > 0) continue;
    const double score = Score(e, now, usage);
    if (score > mine || (score == mine && e.row.sequence < it->second.row.sequence)) ++ahead;
  }
  return ahead;
}

double Lab::PaceOf(const Entry& e, const RigState& rig) const {
  // Realtime pacing runs at the wall clock's speed; fast pacing at the rig's measured pace.
  v1::Pacing pacing = e.row.pacing;
  if (pacing == v1::PACING_UNSPECIFIED && rig.info) pacing = rig.info->default_pacing();
  return pacing == v1::PACING_FAST ? rig.pace : 1.0;
}

double Lab::Remaining(const Entry& e, double now, double pace) const {
  const v1::LabCampaign& c = e.row.campaign;
  const int points = std::max(1, c.points());
  const double planned_s = c.motion_s() * (points - std::min(points, c.points_done())) / points;
  if (c.state() != v1::CAMPAIGN_STATE_RUNNING || e.dispatched_s < 0.0) return planned_s * pace;
  const double elapsed_s = now - e.dispatched_s;
  // Running: by its rig's own progress once it has some (the pace of its runs so far), else by
  // plan.
  if (e.runs_total > 0 && e.last_runs_done > 0 && e.progress_s >= e.dispatched_s) {
    const double f = static_cast<double>(e.last_runs_done) / static_cast<double>(e.runs_total);
    return std::max(0.0, (e.progress_s - e.dispatched_s) / f - elapsed_s);
  }
  return std::max(0.0, planned_s * pace - elapsed_s);
}

std::map<std::string, double> Lab::Forecast(double now) const {
  // List scheduling: each rig in service (a reserved one once its lease ends) is free once its
  // lab campaign's remaining time is over; the queue, in its order, goes to the capable rig free
  // first.
  std::map<std::string, double> free_at, out;
  std::map<std::string, const RigState*> in_service;
  for (const auto& rig : rigs_) {
    const bool reserved = !rig->reservation_id.empty();
    if (!(Dispatchable(*rig, now) || (reserved && Reachable(*rig, now) && rig->admin_state == "active"))) continue;
    in_service[rig->entry.id()] = rig.get();
    free_at[rig->entry.id()] = reserved && rig->reservation_active ? std::max(0.0, rig->reservation_expires_s - now) : 0.0;
  }
  for (const auto& rig : rigs_) {
    if (rig->lab_campaign.empty()) continue;
    const Entry& e = campaigns_.at(rig->lab_campaign);
    const double left = Remaining(e, now, PaceOf(e, *rig));
    out[rig->lab_campaign] = left;
    if (free_at.count(rig->entry.id()) > 0) free_at[rig->entry.id()] = std::max(free_at[rig->entry.id()], left);
  }
  const std::map<std::string, int> usage = Usage();
  std::vector<std::pair<double, const Entry*>> queued;
  for (const auto& [id, e] : campaigns_) {
    if (e.row.campaign.state() == v1::CAMPAIGN_STATE_QUEUED && e.row.campaign.shards_size() == 0) {
      queued.emplace_back(Score(e, now, usage), &e);
    }
  }
  std::stable_sort(queued.begin(), queued.end(), [](const auto& a, const auto& b) {
    return a.first > b.first || (a.first == b.first && a.second->row.sequence < b.second->row.sequence);
  });
  for (const auto& [score, e] : queued) {
    const std::string* best = nullptr;
    for (const std::string& id : e->row.campaign.capable_rigs()) {
      if (free_at.count(id) > 0 && (best == nullptr || free_at[id] < free_at[*best])) best = &id;
    }
    if (best == nullptr) {
      out[e->row.campaign.campaign_id()] = -1.0;
      continue;
    }
    free_at[*best] += Remaining(*e, now, PaceOf(*e, *in_service[*best]));
    out[e->row.campaign.campaign_id()] = free_at[*best];
  }
  return out;
}

v1::LabCampaign Lab::Public(const Entry& e, const std::map<std::string, double>* forecast) const {
  v1::LabCampaign c = e.row.campaign;
  *c.mutable_spec() = e.row.spec;
  c.set_pacing(e.row.pacing);
  c.set_queue_position(std::max(0, QueuePosition(c.campaign_id())));
  if (!Terminal(c.state())) {
    std::map<std::string, double> own;
    if (forecast == nullptr) own = Forecast(MonotonicS());
    const std::map<std::string, double>& eta = forecast != nullptr ? *forecast : own;
    // A sharded campaign ends with its last shard.
    const auto of = [&](const std::string& id) {
      const auto it = eta.find(id);
      return it == eta.end() ? 0.0 : it->second;
    };
    double eta_s = c.shards_size() > 0 ? 0.0 : of(c.campaign_id());
    for (const std::string& shard : c.shards()) {
      if (Terminal(campaigns_.at(shard).row.campaign.state())) continue;
      const double s = of(shard);
      eta_s = (s < 0.0 || eta_s < 0.0) ? -1.0 : std::max(eta_s, s);
    }
    c.set_eta_s(eta_s);
  }
  if (c.state() == v1::CAMPAIGN_STATE_QUEUED && c.shards_size() == 0) {
    // Why it waits: each capable rig's reason not to take it now.
    const double now = MonotonicS();
    std::string waiting;
    for (const auto& rig : rigs_) {
      const auto& capable = c.capable_rigs();
      if (std::find(capable.begin(), capable.end(), rig->entry.id()) == capable.end()) continue;
      std::string why;
      if (!Reachable(*rig, now)) {
        why = "unreachable";
      } else if (rig->admin_state != "active") {
        why = rig->admin_state;
      } else if (!rig->reservation_id.empty()) {
        why = "reserved by " + rig->reserved_by;
      } else if (!config_.health_check().disabled() && !rig->health_ok &&
                 c.health_check_for() != rig->entry.id()) {
        why = rig->checked ? "failed its health check" : "its health check comes first";
      } else if (!rig->lab_campaign.empty()) {
        why = "running " + rig->lab_campaign;
      } else if (!rig->info->running_campaign_id().empty()) {
        why = "running " + rig->info->running_campaign_id() + " (not the lab's)";
      } else {
        why = "free: it is next";
      }
      waiting += (waiting.empty() ? "" : "; ") + rig->entry.id() + ": " + why;
    }
    c.set_waiting(waiting);
  }
  return c;
}

void Lab::Persist(const Entry& e) {
  // One log line per transition: a new state, rig, rig campaign or attempt.
  const v1::LabCampaign& c = e.row.campaign;
  const std::string transition = CampaignStateWord(c.state()) + "|" + c.rig_id() + "|" +
                                 c.rig_campaign_id() + "|" + std::to_string(c.attempt());
  if (transition != e.logged) {
    e.logged = transition;
    const spdlog::level::level_enum level =
        c.state() == v1::CAMPAIGN_STATE_FAILED ? spdlog::level::warn : spdlog::level::info;
    spdlog::log(level, "{} {} {}{}{}{}{}", c.health_check_for().empty() ? "campaign" : "health check",
                c.campaign_id(), CampaignStateWord(c.state()), c.rig_id().empty() ? "" : " on " + c.rig_id(),
                c.rig_campaign_id().empty() ? "" : " as " + c.rig_campaign_id(),
                c.attempt() > 1 ? " (attempt " + std::to_string(c.attempt()) + ")" : "",
                c.error().empty() ? "" : ": " + c.error());
  }
  // The dispatcher's writes: a failed one is said and the next change of the entry writes it again.
  const Status s = store_->Update(e.row);
  if (!s.ok()) spdlog::error("store: {}", s.message());
}

StatusOr<std::vector<int>> Lab::Unfinished(const Entry& e) {
  const v1::LabCampaign& c = e.row.campaign;
  // A block of a point's replicates is finished when each of its replicates is in.
  const StatusOr<std::set<int>> finished = store_->FinishedPoints(
      ResultsId(c), c.first_replicate(), c.replicate_shard() ? e.row.spec.replicates() : 0);
  if (!finished.ok()) return finished.status();
  std::vector<int> out;
  for (int i = 0; i < e.row.spec.points_size(); ++i) {
    if (finished->count(ResultIndex(c, nullptr, i)) == 0) out.push_back(i);
  }
  return out;
}

Lab::Source Lab::SourceOf(const Entry& e, int attempt, const RigState& rig) const {
  Source s;
  s.campaign = e.row.campaign;
  if (const v1::LabAttempt* a = FindAttempt(s.campaign, attempt)) s.attempt = *a;
  s.spec = e.row.spec;
  if (rig.info) s.info = *rig.info;
  s.rig_id = rig.entry.id();
  s.replicates = e.row.spec.replicates();
  const std::string& parent = e.row.campaign.parent_campaign_id();
  s.total = parent.empty() ? s.replicates : campaigns_.at(parent).row.spec.replicates();
  return s;
}

StatusOr<bool> Lab::Take(const Source& source, v1::PointResult point) {
  const v1::LabCampaign& c = source.campaign;
  const v1::LabAttempt* a = source.attempt ? &*source.attempt : nullptr;
  const int index = ResultIndex(c, a, point.point_index());
  if (index < 0) return false;
  *point.add_provenance() = ProvenanceOf(source.info, source.spec, a ? a->points(point.point_index()) : point.point_index());
  point.set_point_index(index);
  point.set_rig_id(source.rig_id);
  if (!c.replicate_shard()) return store_->PutPoint(ResultsId(c), point);
  // A block of replicates: numbered as in the whole campaign, each with its rig, merged.
  for (v1::AxisResult& r : *point.mutable_runs()) {
    r.set_replicate(r.replicate() + c.first_replicate());
    r.set_rig_id(point.rig_id());
  }
  point.clear_stats();
  return store_->MergeReplicates(ResultsId(c), point, c.first_replicate(), source.replicates, source.total);
}

Lab::Dispatch Lab::MakeDispatch(const RigState& rig, const Entry& e) const {
  const v1::LabCampaign& c = e.row.campaign;
  Dispatch d{c.campaign_id(), rig.client.get(), {}};
  *d.request.mutable_spec() = AttemptSpec(e.row.spec, FindAttempt(c, c.attempt()));
  d.request.set_pacing(e.row.pacing);
  d.request.set_request_id(c.campaign_id() + "#" + std::to_string(c.attempt()));
  return d;
}

void Lab::DispatchLoop() {
  while (!stopping_) {
    DispatchOnce();
    std::unique_lock<std::mutex> lock(mutex_);
    wake_.wait_for(lock, std::chrono::milliseconds(100), [this] { return stopping_.load(); });
  }
}

void Lab::DispatchOnce() {
  std::vector<Dispatch> dispatches;
  std::vector<std::string> running;
  std::vector<std::pair<RigState*, std::string>> strays;
  std::vector<RigState*> returned;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const double now = MonotonicS();
    for (auto& rig : rigs_) {
      // Failover: a rig silent for longer than the timeout, by gRPC and by heartbeat, loses its
      // lab campaign.
      if (!rig->lab_campaign.empty() && rig->last_ok_s >= 0.0 && !Alive(*rig, now)) {
        Entry& e = campaigns_.at(rig->lab_campaign);
        v1::LabCampaign& c = e.row.campaign;
        // Its finished points stay the lab's; the others go back to the queue.
        const StatusOr<std::vector<int>> todo = Unfinished(e);
        const std::string left = todo.ok() ? std::to_string(todo->size()) + " of " +
                                                 std::to_string(e.row.spec.points_size()) + " points"
                                           : "its points";
        const bool interrupt = c.on_rig_loss() == v1::RIG_LOSS_POLICY_INTERRUPT;
        std::string why = rig->error.empty() ? "no answer" : rig->error;
        if (heartbeats_ != nullptr) why += "; no heartbeat";
        c.set_error("rig " + rig->entry.id() + " stopped answering (" + why + "): " + left +
                    (interrupt ? " unfinished: interrupted (on_rig_loss), the finished points kept"
                               : " requeued for another capable rig"));
        c.add_history(c.error());
        c.set_state(interrupt ? v1::CAMPAIGN_STATE_INTERRUPTED : v1::CAMPAIGN_STATE_QUEUED);
        if (interrupt) c.set_finished_unix_s(UnixS());
        c.clear_rig_id();
        c.clear_rig_campaign_id();
        c.set_attempt(c.attempt() + 1);
        e.queued_since_s = now;
        e.last_runs_done = -1;
        e.runs_total = 0;
        e.dispatched_s = -1.0;
        e.progress_s = -1.0;
        // This rig is not offered it again until it answers.
        rig->lab_campaign.clear();
        Persist(e);
        if (!c.parent_campaign_id().empty()) UpdateParent(c.parent_campaign_id());
      }
      if (rig->last_ok_s >= 0.0 && !Reachable(*rig, now)) {
        rig->lost = true;    // health-checked again on return
        rig->rescan = true;  // and its runs of lab campaigns looked at again
      }
      if (rig->rescan && Reachable(*rig, now)) {
        // Back: what it finished while away is adopted (after this pass) before it is given
        // anything, so its own finished points are not run again.
        rig->rescan = false;
        returned.push_back(rig.get());
        continue;
      }
      // A lease not renewed lapses: the rig returns to the queue.
      if (rig->reservation_active && now > rig->reservation_expires_s) {
        spdlog::info("reservation {} of {} by {} lapsed", rig->reservation_id, rig->entry.id(),
                     rig->reserved_by);
        rig->reservation_id.clear();
        rig->reserved_by.clear();
        rig->reservation_active = false;
      }
      if (!rig->lab_campaign.empty() && Reachable(*rig, now) && rig->capabilities) {
        // Bound to a campaign whose submission has not been confirmed (labd restarted between
        // the two): submit again, the request id makes it the same rig campaign.
        Entry& e = campaigns_.at(rig->lab_campaign);
        if (e.row.campaign.rig_campaign_id().empty()) dispatches.push_back(MakeDispatch(*rig, e));
        continue;
      }
      if (Reachable(*rig, now) && rig->lab_campaign.empty() && !rig->info->running_campaign_id().empty() &&
          rig->foreign.count(rig->info->running_campaign_id()) == 0) {
        strays.emplace_back(rig.get(), rig->info->running_campaign_id());
      }
      ScheduleCheck(rig.get(), now);
      if (!Dispatchable(*rig, now)) continue;
      if (!rig->info->running_campaign_id().empty() || rig->info->queued() > 0) continue;
      // Until its check passes a rig runs nothing but its check.
      const bool healthy = config_.health_check().disabled() || rig->health_ok;
      const Entry* best = nullptr;
      double best_score = 0.0;
      const std::map<std::string, int> usage = Usage();  // again per rig: a binding changes it
      for (const std::string& id : order_) {
        const Entry& e = campaigns_.at(id);
        if (e.row.campaign.state() != v1::CAMPAIGN_STATE_QUEUED) continue;
        if (e.row.campaign.shards_size() > 0) continue;  // a sharded campaign runs as its shards
        if (!healthy && e.row.campaign.health_check_for() != rig->entry.id()) continue;
        const auto& capable = e.row.campaign.capable_rigs();
        if (std::find(capable.begin(), capable.end(), rig->entry.id()) == capable.end()) continue;
        const double score = Score(e, now, usage);
        if (best == nullptr || score > best_score) best = &e, best_score = score;
      }
      if (best == nullptr) continue;
      Entry& e = campaigns_.at(best->row.campaign.campaign_id());
      v1::LabCampaign& c = e.row.campaign;
      // What is left of it: every point the first time; after a failover the points no rig has
      // finished (a returning rig's may have been adopted meanwhile).
      const StatusOr<std::vector<int>> todo = Unfinished(e);
      if (!todo.ok()) continue;  // the store's error is said by the next write; tried again
      if (todo->empty()) {
        c.set_state(v1::CAMPAIGN_STATE_FINISHED);
        c.set_finished_unix_s(UnixS());
        c.set_points_done(c.points());
        c.add_history("FINISHED: every point was finished by an earlier attempt");
        Persist(e);
        if (!c.parent_campaign_id().empty()) UpdateParent(c.parent_campaign_id());
        continue;
      }
      c.set_state(v1::CAMPAIGN_STATE_RUNNING);
      c.set_rig_id(rig->entry.id());
      c.clear_rig_campaign_id();
      v1::LabAttempt* attempt = c.add_attempts();
      attempt->set_attempt(c.attempt());
      attempt->set_rig_id(rig->entry.id());
      for (const int i : *todo) attempt->add_points(i);
      rig->lab_campaign = c.campaign_id();
      Persist(e);  // bound before it is submitted: a restart submits it to the same rig
      dispatches.push_back(MakeDispatch(*rig, e));
    }
    for (const std::string& id : order_) {
      const Entry& e = campaigns_.at(id);
      if (e.row.campaign.state() == v1::CAMPAIGN_STATE_RUNNING && !e.row.campaign.rig_campaign_id().empty()) {
        running.push_back(id);
      }
    }
  }
  for (Dispatch& d : dispatches) {
    const StatusOr<v1::SubmitCampaignResponse> r = d.client->Submit(d.request);
    std::lock_guard<std::mutex> lock(mutex_);
    Entry& e = campaigns_.at(d.campaign_id);
    if (r.ok()) {
      e.row.campaign.set_rig_campaign_id(r->campaign_id());
      if (e.dispatched_s < 0.0) e.dispatched_s = MonotonicS();
      if (e.row.campaign.attempts_size() > 0) {
        e.row.campaign.mutable_attempts()->rbegin()->set_rig_campaign_id(r->campaign_id());
      }
      if (e.row.campaign.started_unix_s() == 0.0) e.row.campaign.set_started_unix_s(UnixS());
      e.row.campaign.clear_error();
      e.row.campaign.add_history("dispatched to " + e.row.campaign.rig_id() + " as " + r->campaign_id());
      if (!e.row.campaign.parent_campaign_id().empty()) UpdateParent(e.row.campaign.parent_campaign_id());
      Persist(e);
    } else if (r.status().code() == StatusCode::kInvalidArgument ||
               r.status().code() == StatusCode::kOutOfRange) {
      // The rig refuses what the lab's plan of it accepted: a different version of the rig.
      // Not offered to it again.
      e.row.campaign.set_error("rig " + e.row.campaign.rig_id() + " refused it: " + r.status().message());
      auto* capable = e.row.campaign.mutable_capable_rigs();
      capable->erase(std::remove(capable->begin(), capable->end(), e.row.campaign.rig_id()), capable->end());
      for (auto& rig : rigs_) {
        if (rig->lab_campaign == d.campaign_id) rig->lab_campaign.clear();
      }
      e.row.campaign.clear_rig_id();
      e.row.campaign.set_state(capable->empty() ? v1::CAMPAIGN_STATE_FAILED : v1::CAMPAIGN_STATE_QUEUED);
      if (capable->empty()) e.row.campaign.set_finished_unix_s(UnixS());
      Persist(e);
    } else {
      // Unavailable, busy, ...: it stays bound and is submitted again on the next pass.
      e.row.campaign.set_error("dispatch to " + e.row.campaign.rig_id() + ": " + r.status().message());
    }
  }
  for (const std::string& id : running) Follow(id);
  for (const auto& [rig, id] : strays) Reconcile(rig, id);
  for (RigState* rig : returned) Rescan(rig);
}

void Lab::Rescan(RigState* rig) {
  // A rig that answers again: its runs of lab campaigns that ended while it was away (a stale
  // one still running is found as a stray) may hold points nobody else has finished.
  v1::ListCampaignsRequest request;
  request.set_page_size(200);
  const StatusOr<v1::ListCampaignsResponse> listed = rig->client->List(request);
  if (!listed.ok()) return;
  std::vector<std::string> ended;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const v1::Campaign& run : listed->campaigns()) {
      const auto it = campaigns_.find(run.request_id().substr(0, run.request_id().find('#')));
      if (Terminal(run.state()) && it != campaigns_.end() && !Terminal(it->second.row.campaign.state())) {
        ended.push_back(run.campaign_id());
      }
    }
  }
  for (const std::string& id : ended) Reconcile(rig, id);
}

void Lab::Reconcile(RigState* rig, const std::string& rig_campaign_id) {
  const StatusOr<v1::Campaign> on_rig = rig->client->Get(rig_campaign_id);
  if (!on_rig.ok()) return;
  std::string lab_id;
  Source source;
  bool cancel = false, adopt = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const std::string& request = on_rig->request_id();
    const size_t hash = request.find('#');
    const auto it = campaigns_.find(request.substr(0, hash));
    // Looked at once: a campaign submitted to the rig directly, the current attempt, or a stale
    // one (its finished points adopted and, still running, cancelled below, once). A stale run
    // seen ended is looked at again should the rig resume it (a restarted rig does).
    const auto looked_at = [&] {
      rig->foreign.insert(rig_campaign_id);
      if (rig->foreign.size() > 1024) rig->foreign.clear();
    };
    if (it == campaigns_.end() || it->second.row.campaign.rig_campaign_id() == rig_campaign_id) {
      looked_at();
      return;
    }
    const v1::LabCampaign& c = it->second.row.campaign;
    cancel = !Terminal(on_rig->state());
    adopt = !Terminal(c.state());
    if (cancel) looked_at();
    if (!cancel && !adopt) return;
    lab_id = it->first;
    source = SourceOf(it->second, hash == std::string::npos ? -1 : std::atoi(request.c_str() + hash + 1), *rig);
  }
  // Points the stale run finished that no other rig has: the lab's, attributed to this rig.
  int adopted = 0;
  if (adopt) {
    const StatusOr<v1::CampaignResults> results = rig->client->Results(rig_campaign_id);
    if (results.ok()) {
      for (const v1::PointResult& point : results->points()) {
        if (point.stats_size() == 0) continue;
        const StatusOr<bool> stored = Take(source, point);
        if (stored.ok() && *stored) ++adopted;
      }
    }
  }
  std::optional<StatusOr<v1::Campaign>> cancelled;
  if (cancel) cancelled = rig->client->Cancel(rig_campaign_id);
  if (adopted == 0 && !cancel) return;
  std::lock_guard<std::mutex> lock(mutex_);
  Entry& e = campaigns_.at(lab_id);
  std::string what = "rig " + rig->entry.id() + (cancel ? " came back still running it as " : " came back with its run ") +
                     rig_campaign_id;
  if (adopted > 0) {
    what += ": " + std::to_string(adopted) + (adopted == 1 ? " point" : " points") + " it finished meanwhile adopted";
  }
  if (cancelled) {
    what += (adopted > 0 ? "; " : ": ") + std::string(cancelled->ok() ? "cancelled there" :
                                                      "cancelling it there failed (" + cancelled->status().message() + ")");
  }
  e.row.campaign.add_history(what);
  if (adopted > 0) CountFinished(&e);
  Persist(e);
  if (!e.row.campaign.parent_campaign_id().empty()) UpdateParent(e.row.campaign.parent_campaign_id());
}

void Lab::CountFinished(Entry* e) {
  const StatusOr<std::vector<int>> todo = Unfinished(*e);
  if (todo.ok()) e->row.campaign.set_points_done(e->row.spec.points_size() - static_cast<int>(todo->size()));
}

void Lab::Follow(const std::string& campaign_id) {
  client::RigClient* client = nullptr;
  std::string rig_id, rig_campaign;
  Source source;
  int64_t last = -1;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const Entry& e = campaigns_.at(campaign_id);
    if (Terminal(e.row.campaign.state())) return;  // followed to its end already
    rig_id = e.row.campaign.rig_id();
    rig_campaign = e.row.campaign.rig_campaign_id();
    last = e.last_runs_done;
    for (auto& rig : rigs_) {
      if (rig->entry.id() != rig_id || !rig->info) continue;
      client = rig->client.get();
      // The rig campaign's points are the attempt's, at their indices in the lab's results.
      source = SourceOf(e, e.row.campaign.attempt(), *rig);
    }
  }
  if (client == nullptr || rig_campaign.empty()) return;
  const StatusOr<v1::Campaign> on_rig = client->Get(rig_campaign);
  if (!on_rig.ok()) return;  // silent: the poll decides when it is unreachable
  const bool done = Terminal(on_rig->state());
  if (on_rig->runs_done() == last && !done) return;
  const StatusOr<v1::CampaignResults> results = client->Results(rig_campaign);
  if (!results.ok()) return;
  // The worst reading over the check's points, per quantity and axis; NaN for an axis the check
  // does not measure (a roll swing has no pitch reading).
  const double unmeasured = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 4> readings{unmeasured, unmeasured, unmeasured, unmeasured};
  for (const v1::PointResult& point : results->points()) {
    for (const v1::AxisStatistics& s : point.stats()) {
      const size_t axis = s.axis() == "pitch" ? 1 : 0;
      if (!(std::fabs(s.sensitivity_db()) < std::fabs(readings[axis]))) readings[axis] = s.sensitivity_db();
      if (!(std::fabs(s.phase_deg()) < std::fabs(readings[axis + 2]))) readings[axis + 2] = s.phase_deg();
    }
  }
  for (const v1::PointResult& point : results->points()) {
    if (point.runs_size() == 0) continue;
    if (!Take(source, point).ok()) return;  // pulled again on the next pass
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Entry& e = campaigns_.at(campaign_id);
  // Requeued meanwhile, or ended by another call.
  if (e.row.campaign.rig_campaign_id() != rig_campaign || Terminal(e.row.campaign.state())) return;
  if (on_rig->runs_done() != e.last_runs_done) e.progress_s = MonotonicS();
  e.last_runs_done = on_rig->runs_done();
  e.runs_total = on_rig->runs_total();
  CountFinished(&e);
  if (done && !e.row.campaign.health_check_for().empty()) {
    for (auto& rig : rigs_) {
      if (rig->entry.id() == e.row.campaign.health_check_for()) {
        Judge(rig.get(), on_rig->state() == v1::CAMPAIGN_STATE_FINISHED,
              on_rig->state() == v1::CAMPAIGN_STATE_FINISHED ? "" : "the check " +
                  v1::CampaignState_Name(on_rig->state()).substr(15) + ": " + on_rig->message(),
              readings);
      }
    }
  }
  if (done) {
    // The rig's pace: wall seconds per planned motion second (1 in realtime pacing), for ETAs.
    const double planned_s = e.row.campaign.motion_s() *
                             (source.attempt ? source.attempt->points_size() : e.row.spec.points_size()) /
                             std::max(1, e.row.spec.points_size());
    for (auto& rig : rigs_) {
      if (rig->entry.id() == rig_id && e.dispatched_s >= 0.0 && planned_s > 0.0 &&
          on_rig->state() == v1::CAMPAIGN_STATE_FINISHED && on_rig->pacing() == v1::PACING_FAST) {
        rig->pace = std::clamp((MonotonicS() - e.dispatched_s) / planned_s, 1e-4, 10.0);
      }
    }
    e.row.campaign.set_state(on_rig->state());
    e.row.campaign.set_finished_unix_s(UnixS());
    e.row.campaign.add_history(v1::CampaignState_Name(on_rig->state()).substr(15) + " on " + rig_id);
    if (!on_rig->message().empty()) e.row.campaign.set_error(on_rig->message());
    for (auto& rig : rigs_) {
      if (rig->lab_campaign == campaign_id) rig->lab_campaign.clear();
    }
    wake_.notify_all();
  }
  Persist(e);
  if (!e.row.campaign.parent_campaign_id().empty()) UpdateParent(e.row.campaign.parent_campaign_id());
}

void Lab::UpdateParent(const std::string& parent_id) {
  Entry& parent = campaigns_.at(parent_id);
  v1::LabCampaign& p = parent.row.campaign;
  int finished = 0, ended = 0, running = 0;
  v1::CampaignState worst = v1::CAMPAIGN_STATE_FINISHED;
  double started = 0.0;
  std::vector<std::string> rigs;
  for (const std::string& id : p.shards()) {
    const v1::LabCampaign& c = campaigns_.at(id).row.campaign;
    if (c.started_unix_s() > 0.0 && (started == 0.0 || c.started_unix_s() < started)) started = c.started_unix_s();
    if (!c.rig_id().empty() && std::find(rigs.begin(), rigs.end(), c.rig_id()) == rigs.end()) rigs.push_back(c.rig_id());
    if (Terminal(c.state())) {
      ++ended;
      if (c.state() == v1::CAMPAIGN_STATE_FINISHED) ++finished; else worst = c.state();
    } else if (c.state() == v1::CAMPAIGN_STATE_RUNNING) {
      ++running;
    }
  }
  CountFinished(&parent);  // from the lab's results: a point split over replicate shards once
  p.set_started_unix_s(started);
  std::string where;
  for (const std::string& r : rigs) where += (where.empty() ? "" : ",") + r;
  p.set_rig_id(where);
  const v1::CampaignState before = p.state();
  if (ended == p.shards_size()) {
    p.set_state(finished == ended ? v1::CAMPAIGN_STATE_FINISHED : worst);
    if (p.finished_unix_s() == 0.0) p.set_finished_unix_s(UnixS());
  } else if (running > 0 || ended > 0) {
    p.set_state(v1::CAMPAIGN_STATE_RUNNING);
  }
  if (p.state() != before) {
    p.add_history(v1::CampaignState_Name(p.state()).substr(15) + " (" + std::to_string(finished) + "/" +
                  std::to_string(p.shards_size()) + " shards finished, on " + where + ")");
  }
  Persist(parent);
}

StatusOr<v1::LabCampaign> Lab::Get(const std::string& campaign_id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = campaigns_.find(campaign_id);
  if (it == campaigns_.end()) return NotFound("no lab campaign " + QuoteForMessage(campaign_id));
  return Public(it->second);
}

std::vector<v1::LabCampaign> Lab::List() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<v1::LabCampaign> out;
  const std::map<std::string, double> forecast = Forecast(MonotonicS());  // once for the list
  for (const std::string& id : order_) {
    const Entry& e = campaigns_.at(id);
    // Shards and health checks are not listed.
    if (e.row.campaign.parent_campaign_id().empty() && e.row.campaign.health_check_for().empty()) {
      out.push_back(Public(e, &forecast));
    }
  }
  return out;
}

StatusOr<v1::LabCampaign> Lab::Cancel(const std::string& campaign_id, const std::string& caller,
                                      bool admin) {
  std::vector<std::string> shards;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = campaigns_.find(campaign_id);
    if (it != campaigns_.end()) {
      shards.assign(it->second.row.campaign.shards().begin(), it->second.row.campaign.shards().end());
    }
  }
  if (!shards.empty()) {
    // A sharded campaign: each of its shards (their own checks of the caller).
    for (const std::string& id : shards) {
      const StatusOr<v1::LabCampaign> c = Cancel(id, caller, admin);
      if (!c.ok()) return c.status();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    UpdateParent(campaign_id);
    return Public(campaigns_.at(campaign_id));
  }
  client::RigClient* client = nullptr;
  std::string rig_campaign;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = campaigns_.find(campaign_id);
    if (it == campaigns_.end()) return NotFound("no lab campaign " + QuoteForMessage(campaign_id));
    Entry& e = it->second;
    if (!admin && e.row.campaign.submitter() != caller) {
      return PermissionDenied("campaign " + campaign_id + " is " + e.row.campaign.submitter() +
                              "'s: only its submitter or an admin may cancel it");
    }
    if (Terminal(e.row.campaign.state())) {
      return FailedPrecondition("campaign " + campaign_id + " has already ended (" +
                                v1::CampaignState_Name(e.row.campaign.state()) + ")");
    }
    if (e.row.campaign.state() == v1::CAMPAIGN_STATE_QUEUED || e.row.campaign.rig_campaign_id().empty()) {
      e.row.campaign.set_state(v1::CAMPAIGN_STATE_CANCELLED);
      e.row.campaign.set_finished_unix_s(UnixS());
      for (auto& rig : rigs_) {
        if (rig->lab_campaign == campaign_id) rig->lab_campaign.clear();
      }
      CONELAB_RETURN_IF_ERROR(store_->Update(e.row));
      if (!e.row.campaign.parent_campaign_id().empty()) UpdateParent(e.row.campaign.parent_campaign_id());
      return Public(e);
    }
    rig_campaign = e.row.campaign.rig_campaign_id();
    for (auto& rig : rigs_) {
      if (rig->entry.id() == e.row.campaign.rig_id()) client = rig->client.get();
    }
  }
  if (client != nullptr) {
    const StatusOr<v1::Campaign> cancelled = client->Cancel(rig_campaign);
    if (!cancelled.ok()) return Unavailable("cancel on its rig: " + cancelled.status().message());
  }
  Follow(campaign_id);
  return Get(campaign_id);
}

StatusOr<v1::LabCampaignResults> Lab::Results(const std::string& campaign_id) {
  v1::LabCampaignResults out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = campaigns_.find(campaign_id);
    if (it == campaigns_.end()) return NotFound("no lab campaign " + QuoteForMessage(campaign_id));
    out.set_campaign_id(campaign_id);
    out.set_state(it->second.row.campaign.state());
  }
  StatusOr<std::vector<v1::PointResult>> points = store_->Points(campaign_id);
  if (!points.ok()) return points.status();
  for (v1::PointResult& p : *points) *out.add_points() = std::move(p);
  return out;
}

}  // namespace conelab::lab
