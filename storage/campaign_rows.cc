#include "storage/campaign_rows.h"

namespace conelab::storage::rows {

std::string StateName(v1::CampaignState s) { return v1::CampaignState_Name(s); }
v1::CampaignState StateOf(const std::string& name) {
  v1::CampaignState s = v1::CAMPAIGN_STATE_UNSPECIFIED;
  v1::CampaignState_Parse(name, &s);
  return s;
}

std::string Join(const std::vector<std::string>& items) {
  std::string out;
  for (const std::string& s : items) out += (out.empty() ? "" : ",") + s;
  return out;
}

std::vector<std::string> Split(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    out.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

v1::Campaign CampaignFromRow(const Statement& s) {
  v1::Campaign c;
  c.set_campaign_id(s.ColumnText(0));
  c.set_rig_id(s.ColumnText(1));
  c.set_request_id(s.ColumnText(2));
  c.set_name(s.ColumnText(3));
  c.set_state(StateOf(s.ColumnText(4)));
  c.set_priority(static_cast<int>(s.ColumnInt(5)));
  v1::Pacing pacing = v1::PACING_UNSPECIFIED;
  v1::Pacing_Parse(s.ColumnText(6), &pacing);
  c.set_pacing(pacing);
  c.set_submitter(s.ColumnText(7));
  c.set_submitted_unix_s(s.ColumnDouble(8));
  c.set_started_unix_s(s.ColumnDouble(9));
  c.set_finished_unix_s(s.ColumnDouble(10));
  c.set_runs_total(static_cast<int>(s.ColumnInt(11)));
  c.set_runs_done(static_cast<int>(s.ColumnInt(12)));
  c.set_message(s.ColumnText(13));
  c.mutable_spec()->ParseFromString(s.ColumnBlob(14));
  c.set_device_serial(s.ColumnText(15));  // NULL (before schema 6): empty
  return c;
}

}  // namespace conelab::storage::rows
