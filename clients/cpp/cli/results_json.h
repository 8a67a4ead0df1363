// The "points" JSON of `conelab sweep --json` and `conelab campaign results --json`, built from
// the wire messages (conelab.v1.PointResult) so both commands print one shape.
#pragma once

#include <string>
#include <vector>

#include "clients/cpp/cli/json_output.h"
#include "conelab/v1/rig_service.pb.h"

namespace conelab::cli {

JsonArray PointsJson(const std::vector<v1::PointResult>& points);
// The table `sweep` and `campaign results` print without --json.
std::string PointsTable(const JsonValue& result);

}  // namespace conelab::cli
