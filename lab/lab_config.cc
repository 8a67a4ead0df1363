#include "lab/lab_config.h"

#include <cctype>
#include <cmath>
#include <set>
#include <string>

#include "core/common/format.h"

namespace conelab::lab {
namespace {

bool IdCharacters(const std::string& text) {
  if (text.empty() || text.size() > 63) return false;
  for (const char ch : text) {
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_' && ch != '.') return false;
  }
  return true;
}

Status ResolveRigs(v1::LabConfig* c) {
  std::set<std::string> ids;
  for (int i = 0; i < c->rigs_size(); ++i) {
    const v1::LabRigEntry& r = c->rigs(i);
    const std::string field = "rigs[" + std::to_string(i) + "]";
    if (!IdCharacters(r.id())) {
      return InvalidArgument(field + ".id: 1 to 63 letters, digits, '-', '_' or '.', got " +
                             QuoteForMessage(r.id()));
    }
    if (!ids.insert(r.id()).second) return InvalidArgument(field + ".id: " + QuoteForMessage(r.id()) + " is listed twice");
    const Status endpoint = server::CheckListen(r.endpoint());
    if (!endpoint.ok() || r.endpoint().rfind(':') == 0 || r.endpoint().substr(r.endpoint().rfind(':') + 1) == "0") {
      return InvalidArgument(field + ".endpoint must be HOST:PORT with a port 1 to 65535, got " +
                             QuoteForMessage(r.endpoint()));
    }
    for (const std::string& t : r.tags()) {
      if (!IdCharacters(t)) return InvalidArgument(field + ".tags: " + QuoteForMessage(t) + " is not a tag (letters, digits, '-', '_', '.')");
    }
  }
  return Status::Ok();
}

}  // namespace

Status ResolveLabConfig(v1::LabConfig* c, const server::HostResolver& resolve) {
  if (c->listen().empty()) c->set_listen("127.0.0.1:50061");
  CONELAB_RETURN_IF_ERROR(server::CheckListen(c->listen()));
  if (c->db_path().empty()) c->set_db_path("conelab-lab.db");
  if (!c->has_poll_interval_s()) c->set_poll_interval_s(0.5);
  if (!(std::isfinite(c->poll_interval_s()) && c->poll_interval_s() > 0.0 && c->poll_interval_s() <= 60.0)) {
    return InvalidArgument("poll_interval_s must be in (0, 60], got " + FormatNumber(c->poll_interval_s()));
  }
  if (!c->has_rig_timeout_s()) c->set_rig_timeout_s(10.0);
  if (!(std::isfinite(c->rig_timeout_s()) && c->rig_timeout_s() >= 1.0 && c->rig_timeout_s() <= 3600.0)) {
    return InvalidArgument("rig_timeout_s must be in [1, 3600], got " + FormatNumber(c->rig_timeout_s()));
  }
  if (!c->has_aging_per_minute()) c->set_aging_per_minute(1.0);
  if (!(std::isfinite(c->aging_per_minute()) && c->aging_per_minute() >= 0.0 && c->aging_per_minute() <= 6000.0)) {
    return InvalidArgument("aging_per_minute must be in [0, 6000], got " + FormatNumber(c->aging_per_minute()));
  }
  if (!c->has_fair_share_penalty()) c->set_fair_share_penalty(10.0);
  if (!(std::isfinite(c->fair_share_penalty()) && c->fair_share_penalty() >= 0.0 && c->fair_share_penalty() <= 100.0)) {
    return InvalidArgument("fair_share_penalty must be in [0, 100], got " + FormatNumber(c->fair_share_penalty()));
  }
  v1::LabHealthCheck* h = c->mutable_health_check();
  if (h->spec().points_size() == 0) {
    v1::CampaignSpec* spec = h->mutable_spec();
    spec->set_name("health check");
    spec->set_device("ideal");
    spec->set_replicates(1);
    spec->set_seed(1);
    v1::TestPoint* p = spec->add_points();
    p->set_motion(v1::MOTION_CLASSICAL);
    p->set_freq_hz(1.0);
    p->set_cone_angle_deg(3.0);
    p->set_periods(3);
    p->set_settle_s(0.0);
  }
  for (const auto& [tag, spec] : h->spec_by_tag()) {
    if (!IdCharacters(tag)) {
      return InvalidArgument("health_check.spec_by_tag: " + QuoteForMessage(tag) + " is not a tag (letters, digits, '-', '_', '.')");
    }
    if (spec.points_size() == 0) {
      return InvalidArgument("health_check.spec_by_tag[" + tag + "] has no points");
    }
  }
  if (h->interval_s() == 0.0) h->set_interval_s(86400.0);
  if (!(std::isfinite(h->interval_s()) && h->interval_s() >= 0.0 && h->interval_s() <= 31536000.0)) {
    return InvalidArgument("health_check.interval_s must be in [0, 31536000], got " + FormatNumber(h->interval_s()));
  }
  if (h->max_abs_sensitivity_db() == 0.0) h->set_max_abs_sensitivity_db(0.01);
  if (h->max_abs_phase_deg() == 0.0) h->set_max_abs_phase_deg(0.1);
  if (!(h->max_abs_sensitivity_db() > 0.0 && h->max_abs_sensitivity_db() <= 10.0)) {
    return InvalidArgument("health_check.max_abs_sensitivity_db must be in (0, 10]");
  }
  if (!(h->max_abs_phase_deg() > 0.0 && h->max_abs_phase_deg() <= 90.0)) {
    return InvalidArgument("health_check.max_abs_phase_deg must be in (0, 90]");
  }
  if (h->control_min_checks() == 0) h->set_control_min_checks(5);
  if (h->control_min_checks() < 2 || h->control_min_checks() > 1000) {
    return InvalidArgument("health_check.control_min_checks must be in [2, 1000]");
  }
  if (!c->http_listen().empty()) {
    CONELAB_RETURN_IF_ERROR(server::CheckHttpListen(c->http_listen(), c->tls(), c->plaintext(), resolve));
  }
  if (c->dds_domain() < 0 || c->dds_domain() > 232) {
    return InvalidArgument("dds_domain must be in [0, 232], got " + std::to_string(c->dds_domain()));
  }
  CONELAB_RETURN_IF_ERROR(server::ResolveLimits(c->mutable_limits()));
  CONELAB_RETURN_IF_ERROR(ResolveRigs(c));
  return server::ResolveTransport(c->listen(), c->tls(), c->plaintext(), c->tokens(), resolve);
}

}  // namespace conelab::lab
