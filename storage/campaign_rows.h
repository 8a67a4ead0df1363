// Rows of the store's tables as messages, and the small text helpers around them: shared by the
// store's writes (campaign_store.cc) and its reads (campaign_queries.cc). Internal to storage/.
#pragma once

#include <string>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "storage/sqlite.h"

namespace conelab::storage::rows {

std::string StateName(v1::CampaignState s);
v1::CampaignState StateOf(const std::string& name);
// Comma-joined column names, and back.
std::string Join(const std::vector<std::string>& items);
std::vector<std::string> Split(const std::string& text);

// The campaigns table's columns in CampaignFromRow's order.
inline constexpr const char* kCampaignColumns =
    "campaign_id, rig_id, request_id, name, state, priority, pacing, submitter, submitted_unix_s, "
    "started_unix_s, finished_unix_s, runs_total, runs_done, message, spec, device_serial";
v1::Campaign CampaignFromRow(const Statement& s);

}  // namespace conelab::storage::rows
