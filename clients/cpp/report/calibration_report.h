// A calibration report of one campaign (`conelab report`, `conelab lab report`): one
// self-contained HTML file (inline CSS and SVG plots, no script, opens offline) with the fields
// of ISO/IEC 17025 §7.8 (the report's id on every printed page, the lab and rig, the item, the
// dates, the method, the conditions, the results with units and their uncertainty, the reference
// and its traceability, the software and seeds, who authorised it), and its PDF printed by
// headless Chromium. The same input gives the same bytes: only `issued_utc` (pinned with
// --issued-at or SOURCE_DATE_EPOCH) changes with the time it is made.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "conelab/v1/rig_service.pb.h"
#include "core/common/status.h"

namespace conelab::report {

// A rig that ran some of the campaign, as it reported itself.
struct RigDescription {
  std::string rig_id;
  std::string version;
  std::string backend;          // "twin" or a hardware backend
  std::string device_serial;
  std::string geometry_digest;  // FNV-1a 64 of its StewartGeometry
  std::string traceability;     // RigConfig.traceability; empty: not stated
  double servo_rate_hz = 0.0;
  bool has_hexapod = true;      // a turntable rig has none: no platform geometry to name
  bool has_turntable = false;
};

struct ReportInput {
  std::string server;           // "rig server 127.0.0.1:50051" / "lab server …"
  std::string campaign_id;
  std::string campaign_name;
  std::string state;            // "finished", "running", …
  std::string submitter;
  std::string message;          // why it failed or was cancelled
  double submitted_unix_s = 0.0;
  double started_unix_s = 0.0;
  double finished_unix_s = 0.0;
  std::string progress;         // "12 of 12 runs"
  v1::CampaignSpec spec;        // as run
  std::vector<v1::PointResult> points;
  std::vector<uint64_t> point_seeds;  // by point index (0: not known)
  // The inclinometer each point ran with, by point index (a lab's campaign may run on rigs with
  // different devices mounted); empty entries: the only rig's.
  std::vector<std::string> point_serials;
  std::string pacing;           // "realtime", "fast"
  std::vector<RigDescription> rigs;
  // Filled in by the operator.
  std::string lab_name;
  std::string lab_address;
  std::string customer;
  std::string authorized_by;    // empty: a draft, not authorised
  std::string issued_utc;       // ISO 8601, "2026-12-23T10:00:00Z"
};

struct Report {
  std::string id;    // "CR-" + campaign id + "-" + 8 hex digits of the content
  std::string html;
};

// The report. Its id is a digest of all it says, the issue time included: the same campaign,
// fields and issue time give the same id (and the same bytes); a re-issue is another report.
Report RenderReport(const ReportInput& input);

// Whether any point has its statistics (something to authorise).
bool HasResults(const ReportInput& in);

// "2026-12-23T10:00:00Z" of a Unix time (whole seconds, UTC).
std::string IsoUtc(double unix_s);
// The Unix time of an ISO 8601 UTC time "YYYY-MM-DDTHH:MM:SSZ"; INVALID_ARGUMENT otherwise.
StatusOr<int64_t> ParseIsoUtc(const std::string& text);

// Prints `html` to `pdf_path` with headless Chromium (`chromium` on PATH, or $CONELAB_CHROMIUM)
// and sets the PDF's creation and modification dates to `issued_unix_s`, so that the same
// report prints to the same bytes. The file appears whole or not at all (written beside it,
// then renamed). UNAVAILABLE when no Chromium is installed (deploy/setup.sh installs it).
Status PrintPdf(const std::string& html, const std::string& pdf_path, int64_t issued_unix_s);

// Writes `text` to `path` whole or not at all (a temporary file beside it, then renamed).
Status WriteFileAtomically(const std::string& path, const std::string& text);

}  // namespace conelab::report
