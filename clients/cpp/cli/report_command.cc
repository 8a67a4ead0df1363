// `conelab report ID --out FILE.html|FILE.pdf` (from a rig server) and `conelab lab report`
// (from a lab server): a campaign's calibration report (clients/cpp/report/).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <map>
#include <cstdlib>
#include <ctime>

#include "clients/cpp/cli/commands.h"
#include "clients/cpp/cli/server_connection.h"
#include "clients/cpp/report/calibration_report.h"
#include "proto/convert/geometry_convert.h"
#include "rig/plan.h"

namespace conelab::cli {
namespace {

std::vector<OptionSpec> ReportOptions(const std::string& server_help) {
  std::vector<OptionSpec> options = {
      {"out", "FILE", "the report: FILE.html (self-contained, opens offline) or FILE.pdf (printed by headless Chromium)"},
      {"authorized-by", "NAME", "who authorises the report (without it the report is a draft)"},
      {"lab-name", "TEXT", "the laboratory's name"},
      {"lab-address", "TEXT", "the laboratory's address"},
      {"customer", "TEXT", "the customer's name and address"},
      {"issued-at", "TIME", "the issue time printed, YYYY-MM-DDTHH:MM:SSZ (default $SOURCE_DATE_EPOCH, else now): "
                            "the same campaign and fields give the same file, byte for byte"},
      {"server", "HOST:PORT", server_help},
      JsonOption()};
  for (const OptionSpec& o : ConnectionOptions()) options.push_back(o);
  return options;
}

// An operator's field: printable text of at most 512 bytes.
std::string OperatorField(const ParsedArgs& args, const std::string& name) {
  const std::string value = args.Optional(name).value_or("");
  if (value.size() > 512) throw UsageError("--" + name + ": at most 512 bytes, got " + std::to_string(value.size()));
  for (const char c : value) {
    if (static_cast<unsigned char>(c) < 0x20) throw UsageError("--" + name + ": no control characters");
  }
  return value;
}

struct Target {
  std::string path;
  bool pdf;
};

Target OutFile(const ParsedArgs& args) {
  const std::string path = args.Required("out", "the report file, FILE.html or FILE.pdf");
  std::string lower = path;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const auto ends = [&](const std::string& suffix) {
    return lower.size() > suffix.size() && lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) == 0;
  };
  if (ends(".pdf")) return {path, true};
  if (ends(".html") || ends(".htm")) return {path, false};
  throw UsageError("--out must name a .html or a .pdf file, got '" + path + "'");
}

int64_t IssuedAt(const ParsedArgs& args) {
  if (args.Has("issued-at")) {
    StatusOr<int64_t> t = report::ParseIsoUtc(*args.Optional("issued-at"));
    if (!t.ok()) throw UsageError("--issued-at: " + t.status().message());
    return *t;
  }
  if (const char* epoch = std::getenv("SOURCE_DATE_EPOCH"); epoch != nullptr && *epoch != '\0') {
    char* end = nullptr;
    const long long t = std::strtoll(epoch, &end, 10);
    if (*end != '\0' || t < 0 || t > 253402300799LL) {
      throw UsageError("SOURCE_DATE_EPOCH must be whole seconds since 1970 (up to year 9999), got '" +
                       std::string(epoch) + "'");
    }
    return t;
  }
  return static_cast<int64_t>(std::time(nullptr));
}

void FillOperatorFields(const ParsedArgs& args, report::ReportInput* in) {
  in->lab_name = OperatorField(args, "lab-name");
  in->lab_address = OperatorField(args, "lab-address");
  in->customer = OperatorField(args, "customer");
  in->authorized_by = OperatorField(args, "authorized-by");
  if (args.Has("authorized-by") && in->authorized_by.find_first_not_of(' ') == std::string::npos) {
    throw UsageError("--authorized-by: a name (and function), not blank");
  }
}

// What the operator may not sign, and an issue time before the measurements.
void CheckIssuable(const report::ReportInput& in, int64_t issued) {
  if (!in.authorized_by.empty() && (in.lab_name.empty() || in.lab_address.empty() || in.customer.empty())) {
    throw UsageError("--authorized-by: an authorised report names the laboratory (--lab-name, --lab-address) and "
                     "the customer (--customer); without them it is a draft");
  }
  if (!in.authorized_by.empty() && !report::HasResults(in)) {
    throw UsageError("--authorized-by: campaign " + in.campaign_id + " (" + in.state +
                     ") has no point with all its replicates: nothing to authorise");
  }
  const double last = std::max({in.submitted_unix_s, in.started_unix_s, in.finished_unix_s});
  if (static_cast<double>(issued) + 1.0 <= std::floor(last)) {
    throw UsageError("the issue time " + report::IsoUtc(static_cast<double>(issued)) + " is before the campaign's " +
                     (in.finished_unix_s > 0.0 ? "end" : "last event") + " (" + report::IsoUtc(last) +
                     "): give --issued-at (or SOURCE_DATE_EPOCH) at or after it");
  }
}

// Writes the report and says where.
JsonValue Write(const Target& target, int64_t issued, report::ReportInput in) {
  CheckIssuable(in, issued);
  const auto start = std::chrono::steady_clock::now();
  in.issued_utc = report::IsoUtc(static_cast<double>(issued));
  const report::Report r = report::RenderReport(in);
  const Status written = target.pdf ? report::PrintPdf(r.html, target.path, issued)
                                    : report::WriteFileAtomically(target.path, r.html);
  if (!written.ok()) Throw(written);
  JsonValue j;
  j["report_id"] = r.id;
  j["out"] = target.path;
  j["format"] = target.pdf ? "pdf" : "html";
  j["campaign_id"] = in.campaign_id;
  j["state"] = in.state;
  j["issued_utc"] = in.issued_utc;
  j["authorized_by"] = in.authorized_by;
  j["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return j;
}

std::string WroteText(const JsonValue& j) {
  std::string text = "wrote " + j.at("out").get<std::string>() + " (report " + j.at("report_id").get<std::string>() + ")";
  if (j.at("state").get_ref<const std::string&>() != "finished") {
    text += "; the campaign is " + j.at("state").get<std::string>() + ": the report says it is incomplete";
  }
  if (j.at("authorized_by").get_ref<const std::string&>().empty()) text += "; a draft (no --authorized-by)";
  return text + "\n";
}

report::RigDescription Describe(const v1::RigInfo& info) {
  return {info.rig_id(), info.version(), info.backend(), info.device_serial(), GeometryDigest(info.geometry()),
          info.traceability(), info.servo_rate_hz(), !info.no_hexapod(), info.has_turntable()};
}

std::string PacingText(v1::Pacing p) {
  return p == v1::PACING_FAST ? "fast" : p == v1::PACING_REALTIME ? "realtime" : "";
}

JsonValue RigReport(const ParsedArgs& args) {
  const Target target = OutFile(args);
  const int64_t issued = IssuedAt(args);
  report::ReportInput in;
  FillOperatorFields(args, &in);
  client::RigClient rig = Client(args);
  const std::string id = RigCampaignId(args, rig);
  const v1::Campaign c = Check(rig.Get(id));
  const v1::CampaignResults results = Check(rig.Results(id));
  const v1::RigInfo info = Check(rig.Info());
  in.server = "rig server " + rig.target();
  in.campaign_id = c.campaign_id();
  in.campaign_name = c.name();
  in.state = CampaignStateWord(c.state());
  in.submitter = c.submitter();
  in.message = c.message();
  in.submitted_unix_s = c.submitted_unix_s();
  in.started_unix_s = c.started_unix_s();
  in.finished_unix_s = c.finished_unix_s();
  in.progress = std::to_string(c.runs_done()) + " of " + std::to_string(c.runs_total()) + " runs";
  in.spec = c.spec();
  in.pacing = PacingText(c.pacing());
  in.points.assign(results.points().begin(), results.points().end());
  for (int i = 0; i < c.spec().points_size(); ++i) in.point_seeds.push_back(PointSeed(c.spec(), i));
  // The serial recorded with the campaign (when it was admitted), else the rig's now.
  if (!c.device_serial().empty()) in.point_serials.assign(static_cast<size_t>(c.spec().points_size()), c.device_serial());
  in.rigs.push_back(Describe(info));
  return Write(target, issued, std::move(in));
}

JsonValue LabReport(const ParsedArgs& args) {
  const Target target = OutFile(args);
  const int64_t issued = IssuedAt(args);
  report::ReportInput in;
  FillOperatorFields(args, &in);
  client::LabClient lab = Lab(args);
  const std::string id = LabCampaignId(args, lab);
  const v1::LabCampaign c = Check(lab.Get(id));
  const v1::LabCampaignResults results = Check(lab.Results(id));
  in.server = "lab server " + lab.target();
  in.campaign_id = c.campaign_id();
  in.campaign_name = c.name();
  in.state = CampaignStateWord(c.state());
  in.submitter = c.submitter();
  in.message = c.error();
  in.submitted_unix_s = c.created_unix_s();
  in.started_unix_s = c.started_unix_s();
  in.finished_unix_s = c.finished_unix_s();
  in.progress = std::to_string(c.points_done()) + " of " + std::to_string(c.points()) + " points";
  in.spec = c.spec();
  in.pacing = PacingText(c.pacing() != v1::PACING_UNSPECIFIED ? c.pacing() : c.spec().pacing());
  in.points.assign(results.points().begin(), results.points().end());
  // The rigs' stages as the lab knows them (a turntable rig has no platform geometry to name).
  std::map<std::string, std::pair<bool, bool>> stages;
  if (StatusOr<v1::ListRigsResponse> rigs = lab.Rigs(); rigs.ok()) {
    for (const v1::LabRig& r : rigs->rigs()) stages[r.rig_id()] = {r.has_hexapod(), r.has_turntable()};
  }
  // The rigs, seeds and serials as the lab recorded them with each point (where its runs come from).
  const size_t n = static_cast<size_t>(std::max(c.spec().points_size(), c.points()));
  in.point_seeds.assign(n, 0);
  in.point_serials.assign(n, "");
  for (const v1::PointResult& p : results.points()) {
    for (const v1::Provenance& source : p.provenance()) {
      const size_t i = static_cast<size_t>(p.point_index());
      if (i < n && in.point_seeds[i] == 0) in.point_seeds[i] = source.seed();
      if (i < n && in.point_serials[i].empty()) in.point_serials[i] = source.device_serial();
      const bool known = std::any_of(in.rigs.begin(), in.rigs.end(),
                                     [&](const report::RigDescription& r) { return r.rig_id == source.rig_id(); });
      if (!known) {
        const auto it = stages.find(source.rig_id());
        in.rigs.push_back({source.rig_id(), source.version(), source.backend(), source.device_serial(),
                           source.geometry_digest(), source.traceability(), source.servo_rate_hz(),
                           it == stages.end() || it->second.first, it != stages.end() && it->second.second});
      }
    }
  }
  return Write(target, issued, std::move(in));
}

}  // namespace

std::vector<CommandSpec> ReportCommands() {
  return {
      {"report", "a campaign's calibration report (ISO/IEC 17025 §7.8 fields, plots, uncertainties) as "
                 "self-contained HTML or PDF",
       ReportOptions("the rig server (default $CONELAB_SERVER, else 127.0.0.1:50051)"), RigReport, "ID", WroteText},
      {"lab report", "the calibration report of a lab campaign, as `report` prints it from a rig server",
       ReportOptions("the lab server (default $CONELAB_LAB_SERVER, else 127.0.0.1:50061)"), LabReport, "ID", WroteText},
  };
}

}  // namespace conelab::cli
