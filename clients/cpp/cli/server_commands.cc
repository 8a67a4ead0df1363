// Commands that talk to a rig server (conelab-rigd) over gRPC, and `stream` (DDS).
#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <thread>

#include "clients/cpp/cli/commands.h"
#include "clients/cpp/cli/progress_bar.h"
#include "clients/cpp/cli/results_json.h"
#include "clients/cpp/cli/server_connection.h"
#include "clients/cpp/cli/text_table.h"
#include "clients/cpp/client/lab_client.h"
#include "clients/cpp/client/rig_client.h"
#include "clients/cpp/report/calibration_report.h"
#include "core/common/format.h"
#include "core/math/units.h"
#include "proto/convert/json_message.h"
#include "proto/dds/dds_streams.h"
#include "auth/token.h"

namespace conelab::cli {

constexpr const char* kDefaultServer = "127.0.0.1:50051";
constexpr const char* kDefaultLab = "127.0.0.1:50061";

std::vector<OptionSpec> ConnectionOptions() {
  return {{"token-file", "FILE", "file holding the bearer token (or $CONELAB_TOKEN_FILE, or the "
                                 "token in $CONELAB_TOKEN)"},
          {"ca", "FILE", "PEM CA of the server's certificate: connect with TLS (or $CONELAB_CA)"},
          {"cert", "FILE", "PEM client certificate, for mutual TLS (or $CONELAB_CERT)"},
          {"key", "FILE", "PEM key of the client certificate (or $CONELAB_KEY)"}};
}

std::string ServerAddress(const ParsedArgs& args, const char* env, const char* fallback) {
  std::string address = args.Optional("server").value_or("");
  std::string from = "--server";
  if (address.empty()) {
    const char* value = std::getenv(env);
    address = value != nullptr && *value != '\0' ? value : fallback;
    from = value != nullptr && *value != '\0' ? std::string("$") + env : "the default";
  }
  // HOST:PORT (a name, an IPv4 address or [IPv6]), the port in [1, 65535]: nothing else reaches
  // gRPC, where "http://..." is a name lookup and a port of 99999 wraps.
  const size_t colon = address.rfind(':');
  const std::string host = colon == std::string::npos ? "" : address.substr(0, colon);
  const std::string port = colon == std::string::npos ? "" : address.substr(colon + 1);
  const bool digits = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
  const long number = digits ? std::strtol(port.c_str(), nullptr, 10) : 0;
  const bool bracketed = host.size() > 2 && host.front() == '[' && host.back() == ']';
  const bool plain_host = !host.empty() && host.find_first_of(":/[] ") == std::string::npos;
  if (!digits || number < 1 || number > 65535 || !(bracketed || plain_host)) {
    throw UsageError(from + " must be HOST:PORT with a port in [1, 65535] (e.g. 127.0.0.1:50051, [::1]:50051), got '" +
                     address + "'");
  }
  return address;
}

client::RigClient Client(const ParsedArgs& args) {
  const std::string address = ServerAddress(args, "CONELAB_SERVER", kDefaultServer);
  StatusOr<client::Connection> connection =
      client::LoadConnection(args.Optional("token-file").value_or(""), args.Optional("ca").value_or(""),
                             args.Optional("cert").value_or(""), args.Optional("key").value_or(""));
  if (!connection.ok()) throw UsageError(connection.status().message());
  return client::RigClient(address, *std::move(connection));
}

client::LabClient Lab(const ParsedArgs& args) {
  const std::string address = ServerAddress(args, "CONELAB_LAB_SERVER", kDefaultLab);
  StatusOr<client::Connection> connection =
      client::LoadConnection(args.Optional("token-file").value_or(""), args.Optional("ca").value_or(""),
                             args.Optional("cert").value_or(""), args.Optional("key").value_or(""));
  if (!connection.ok()) throw UsageError(connection.status().message());
  return client::LabClient(address, *connection);
}

namespace {

// Ids are lower-case: a prefix typed in capitals ("A02") finds them too.
std::string LowerCase(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

// The ids among `matches` the prefix names: exactly one, or a UsageError (none: "" — the
// caller passes the prefix on and the server answers NOT_FOUND).
std::string UniqueMatch(const std::string& given, std::vector<std::string> matches) {
  if (matches.size() == 1) return matches[0];
  if (matches.empty()) return "";
  std::sort(matches.begin(), matches.end());
  std::string listed;
  for (size_t i = 0; i < matches.size() && i < 5; ++i) listed += (i ? ", " : "") + matches[i];
  throw UsageError("campaign id " + QuoteForMessage(given) + " is ambiguous: " + listed +
                   (matches.size() > 5 ? ", ..." : "") + " begin with it (give more of the id)");
}

}  // namespace

std::string RigCampaignId(const ParsedArgs& args, client::RigClient& rig) {
  const std::string given = *args.Optional("_");
  constexpr size_t kFullLength = 36;  // "cmp-" and 32 hex digits
  if (given.size() >= kFullLength || given.empty()) return given;
  // "1a2b" is read as cmp-1a2b… first ("c" names the ids whose hex begins with c, not every
  // id); as typed only when that finds none.
  const std::string lower = LowerCase(given);
  const bool whole = lower.rfind("cmp-", 0) == 0;
  for (const std::string& prefix : whole ? std::vector<std::string>{lower}
                                         : std::vector<std::string>{"cmp-" + lower, lower}) {
    v1::ListCampaignsRequest request;
    request.set_campaign_id_prefix(prefix);
    request.set_page_size(6);
    const v1::ListCampaignsResponse page = Check(rig.List(request));
    std::vector<std::string> ids;
    for (const v1::Campaign& c : page.campaigns()) ids.push_back(c.campaign_id());
    if (const std::string id = UniqueMatch(given, ids); !id.empty()) return id;
  }
  return given;
}

std::string LabCampaignId(const ParsedArgs& args, client::LabClient& lab) {
  const std::string given = *args.Optional("_");
  if (given.empty()) return given;
  const v1::ListLabCampaignsResponse all = Check(lab.List());
  const std::string lower = LowerCase(given);
  const bool whole = lower.rfind("lab-", 0) == 0 || lower.rfind("chk-", 0) == 0;
  for (const std::string& prefix : whole ? std::vector<std::string>{lower}
                                         : std::vector<std::string>{"lab-" + lower, lower}) {
    std::vector<std::string> ids;
    for (const v1::LabCampaign& c : all.campaigns()) {
      if (c.campaign_id() == given) return given;
      if (c.campaign_id().rfind(prefix, 0) == 0) ids.push_back(c.campaign_id());
    }
    if (const std::string id = UniqueMatch(given, ids); !id.empty()) return id;
  }
  return given;
}

// Bad input the server refused (it names the field): exit 2.
bool IsInputError(const Status& s) {
  return s.code() == StatusCode::kInvalidArgument || s.code() == StatusCode::kOutOfRange ||
         s.code() == StatusCode::kNotFound || s.code() == StatusCode::kFailedPrecondition ||
         s.code() == StatusCode::kAlreadyExists;
}

// A server error: bad input is exit 2, the rest (named by its status code) exit 1.
[[noreturn]] void Throw(const Status& s) {
  if (IsInputError(s)) throw UsageError(s.message());
  if (s.code() == StatusCode::kUnimplemented) {
    throw ServerRefusal("UNIMPLEMENTED: the server does not offer this call (a rig server's command sent to a lab "
                        "server, or a lab command (conelab lab ...) to a rig server?)" +
                        (s.message().empty() ? std::string() : ": " + s.message()));
  }
  throw ServerRefusal(std::string(StatusCodeName(s.code())) + ": " + s.message());
}

namespace {

OptionSpec ServerOption() {
  return {"server", "HOST:PORT", "the rig server (default $CONELAB_SERVER, else 127.0.0.1:50051)"};
}

std::string PacingName(v1::Pacing p) {
  return p == v1::PACING_FAST ? "fast" : p == v1::PACING_REALTIME ? "realtime" : "default";
}

JsonValue CampaignJson(const v1::Campaign& c) {
  JsonValue j;
  j["campaign_id"] = c.campaign_id();
  j["rig_id"] = c.rig_id();
  j["name"] = c.name();
  j["state"] = CampaignStateWord(c.state());
  j["runs_done"] = c.runs_done();
  j["runs_total"] = c.runs_total();
  j["pacing"] = PacingName(c.pacing());
  j["priority"] = c.priority();
  j["submitter"] = c.submitter();
  j["request_id"] = c.request_id();
  j["submitted_unix_s"] = c.submitted_unix_s();
  j["started_unix_s"] = c.started_unix_s();
  j["finished_unix_s"] = c.finished_unix_s();
  j["message"] = c.message();
  j["device_serial"] = c.device_serial();
  if (c.has_spec()) j["points"] = c.spec().points_size();
  return j;
}

JsonValue InfoJson(const v1::RigInfo& info);

JsonValue RigInfo(const ParsedArgs& args) { return InfoJson(Check(Client(args).Info())); }

JsonValue RigReset(const ParsedArgs& args) { return InfoJson(Check(Client(args).ResetFaults())); }

JsonValue InfoJson(const v1::RigInfo& info) {
  JsonValue j;
  j["rig_id"] = info.rig_id();
  j["version"] = info.version();
  j["servo_rate_hz"] = info.servo_rate_hz();
  j["max_frequency_hz"] = info.max_frequency_hz();
  j["home_height_m"] = info.geometry().home_height_m();
  j["leg_min_m"] = info.geometry().leg_min_m();
  j["leg_max_m"] = info.geometry().leg_max_m();
  JsonArray envelope;
  for (const v1::EnvelopeSample& e : info.envelope()) {
    JsonValue s;
    s["freq_hz"] = e.freq_hz();
    s["max_cone_angle_deg"] = e.max_cone_angle_deg();
    s["limiting"] = e.limiting();
    envelope.push_back(std::move(s));
  }
  j["envelope"] = std::move(envelope);
  JsonArray devices, presets;
  for (const std::string& d : info.device_profiles()) devices.emplace_back(d);
  for (const std::string& p : info.presets()) presets.emplace_back(p);
  j["device_profiles"] = std::move(devices);
  j["presets"] = std::move(presets);
  j["has_turntable"] = info.has_turntable();
  j["no_hexapod"] = info.no_hexapod();
  j["device_serial"] = info.device_serial();
  j["default_pacing"] = PacingName(info.default_pacing());
  j["queued"] = info.queued();
  j["running_campaign_id"] = info.running_campaign_id();
  j["running_point_index"] = info.running_point_index();
  j["traceability"] = info.traceability();
  j["fault"] = info.fault();
  j["storage_error"] = info.storage_error();
  j["backend"] = info.backend();
  JsonValue safety;
  safety["max_tracking_error_m"] = info.safety().max_tracking_error_m();
  safety["stroke_margin_m"] = info.safety().stroke_margin_m();
  safety["max_point_duration_s"] = info.safety().max_point_duration_s();
  safety["max_campaign_motion_s"] = info.safety().max_campaign_motion_s();
  j["safety"] = std::move(safety);
  j["max_points_per_campaign"] = info.max_points_per_campaign();
  JsonValue counters;
  counters["realtime_cycles"] = static_cast<int64_t>(info.counters().realtime_cycles());
  counters["realtime_late_cycles"] = static_cast<int64_t>(info.counters().realtime_late_cycles());
  counters["realtime_max_lag_s"] = info.counters().realtime_max_lag_s();
  counters["dds_published"] = static_cast<int64_t>(info.counters().dds_published());
  counters["dds_dropped"] = static_cast<int64_t>(info.counters().dds_dropped());
  j["counters"] = std::move(counters);
  return j;
}

// The options a rig's and a lab's submission share: the campaign (--preset/--spec with its
// overrides), --pacing, --priority in [lowest, 100], --request-id.
template <typename Request>
void FillSubmission(const ParsedArgs& args, int lowest_priority, Request* request,
                    std::string* text, std::string* path) {
  *request->mutable_spec() = CampaignFromArgs(args, text, path);
  if (args.Has("pacing")) {
    request->set_pacing(args.Choice("pacing", {"realtime", "fast"}, "pacing") == "fast"
                            ? v1::PACING_FAST
                            : v1::PACING_REALTIME);
  }
  if (args.Has("priority")) {
    request->set_priority(static_cast<int>(
        args.WholeNumber("priority", Range{static_cast<double>(lowest_priority), 100, false, false, ""}, "priority")));
  }
  if (args.Has("request-id")) request->set_request_id(*args.Optional("request-id"));
}

JsonValue Submit(const ParsedArgs& args) {
  std::string text, path;
  v1::SubmitCampaignRequest request;
  FillSubmission(args, -100, &request, &text, &path);
  StatusOr<v1::SubmitCampaignResponse> r = Client(args).Submit(request);
  // A field's error names its line in the file; a refusal of another kind is not the file's.
  if (!r.ok() && !path.empty() &&
      (r.status().code() == StatusCode::kInvalidArgument ||
       r.status().code() == StatusCode::kOutOfRange)) {
    Throw(Status(r.status().code(), "--spec: " +
                                        LocateFieldError(r.status(), text, path).message()));
  }
  const v1::SubmitCampaignResponse response = Check(std::move(r));
  JsonValue j;
  j["campaign_id"] = response.campaign_id();
  j["created"] = response.created();
  j["queue_position"] = response.queue_position();
  return j;
}

JsonValue List(const ParsedArgs& args) {
  v1::ListCampaignsRequest request;
  if (args.Has("state")) {
    const std::string s = args.Choice("state", {"queued", "running", "finished", "cancelled", "failed", "interrupted"},
                                      "campaign state");
    v1::CampaignState state = v1::CAMPAIGN_STATE_UNSPECIFIED;
    std::string upper = "CAMPAIGN_STATE_" + s;
    for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    v1::CampaignState_Parse(upper, &state);
    request.add_states(state);
  }
  if (args.Has("name")) request.set_name_contains(*args.Optional("name"));
  if (args.Has("submitter")) request.set_submitter(*args.Optional("submitter"));
  if (args.Has("device")) request.set_device(*args.Optional("device"));
  if (args.Has("device-serial")) request.set_device_serial(*args.Optional("device-serial"));
  for (const char* bound : {"after", "before"}) {
    if (!args.Has(bound)) continue;
    StatusOr<int64_t> t = report::ParseIsoUtc(*args.Optional(bound));
    if (!t.ok()) throw UsageError("--" + std::string(bound) + ": " + t.status().message());
    if (std::string(bound) == "after") {
      request.set_submitted_after_unix_s(static_cast<double>(*t));
    } else {
      request.set_submitted_before_unix_s(static_cast<double>(*t));
    }
  }
  if (request.submitted_after_unix_s() > 0.0 && request.submitted_before_unix_s() > 0.0 &&
      request.submitted_after_unix_s() >= request.submitted_before_unix_s()) {
    throw UsageError("--after must be before --before: nothing is submitted in [" + *args.Optional("after") + ", " +
                     *args.Optional("before") + ")");
  }
  if (args.Has("limit")) {
    request.set_page_size(static_cast<int>(args.WholeNumber("limit", Range{1, 1000, false, false, ""}, "campaigns")));
  }
  if (args.Has("page-token")) request.set_page_token(*args.Optional("page-token"));
  const v1::ListCampaignsResponse response = Check(Client(args).List(request));
  JsonArray campaigns;
  for (const v1::Campaign& c : response.campaigns()) campaigns.push_back(CampaignJson(c));
  JsonValue j;
  j["campaigns"] = std::move(campaigns);
  j["next_page_token"] = response.next_page_token();
  return j;
}

std::string ListTable(const JsonValue& result) {
  TextTable table;
  using Align = TextTable::Align;
  for (const char* h : {"campaign_id", "state"}) table.AddColumn(h, Align::kLeft);
  table.AddColumn("runs");
  for (const char* h : {"pacing", "submitted (UTC)", "submitter", "device serial", "name"}) {
    table.AddColumn(h, Align::kLeft);
  }
  for (const JsonValue& c : result.at("campaigns")) {
    table.AddRow({c.at("campaign_id").get<std::string>(), c.at("state").get<std::string>(),
                  std::to_string(c.at("runs_done").get<int64_t>()) + "/" + std::to_string(c.at("runs_total").get<int64_t>()),
                  c.at("pacing").get<std::string>(), UtcTimeText(c.at("submitted_unix_s").get<double>()),
                  c.at("submitter").get<std::string>(), c.at("device_serial").get<std::string>(),
                  c.at("name").get<std::string>()});
  }
  std::string out = table.Render();
  if (!result.at("next_page_token").get_ref<const std::string&>().empty()) {
    out += "(more: --page-token " + result.at("next_page_token").get_ref<const std::string&>() + ")\n";
  }
  return out;
}

JsonValue Show(const ParsedArgs& args) {
  client::RigClient rig = Client(args);
  return CampaignJson(Check(rig.Get(RigCampaignId(args, rig))));
}

// `campaign trace`: one run's stored trace, the platform's (pose, legs) or the device's (its
// tilt), as CSV with a header row of names with units, or as JSON {"columns", "rows"}.
JsonValue Trace(const ParsedArgs& args) {
  v1::GetPointTraceRequest request;
  client::RigClient rig = Client(args);
  request.set_campaign_id(RigCampaignId(args, rig));
  request.set_point_index(static_cast<int>(args.WholeNumber("point", Range{0, 1e6, false, false, ""}, "point index")));
  request.set_replicate(
      args.Has("replicate") ? static_cast<int>(args.WholeNumber("replicate", Range{0, 1e6, false, false, ""}, "replicate"))
                            : 0);
  // "tilt" is the stream's name in the API, Python and SQL: the same as "device".
  std::string source = args.Has("source") ? args.Choice("source", {"platform", "device", "tilt"}, "trace") : "platform";
  if (source == "tilt") source = "device";
  request.set_stream(source == "device" ? "tilt" : "platform");
  if (args.Has("decimation")) {
    request.set_decimation(static_cast<int>(args.WholeNumber("decimation", Range{1, 1e6, false, false, ""}, "every Nth")));
  }
  // --json is --format json, as for every command.
  const std::string format = args.Has("format") ? args.Choice("format", {"csv", "json"}, "output format")
                             : args.Flag("json") ? "json" : "csv";
  if (args.Flag("json") && format == "csv") throw UsageError("--json with --format csv: one or the other");
  const v1::PointTrace trace = Check(rig.Trace(request));
  const int columns = trace.columns_size();
  std::string out;
  if (format == "csv") {
    for (int c = 0; c < columns; ++c) out += (c == 0 ? "" : ",") + trace.columns(c);
    out += "\n";
    // Each value in its shortest form that reads back to the same double (0.011, not
    // 0.010999999999999999).
    char number[40];
    for (int r = 0; r < trace.samples(); ++r) {
      for (int c = 0; c < columns; ++c) {
        const auto printed = std::to_chars(number, number + sizeof number, trace.values(r * columns + c));
        out += (c == 0 ? "" : ",") + std::string(number, printed.ptr);
      }
      out += "\n";
    }
  } else {
    JsonValue j;
    JsonArray names, rows;
    for (const std::string& c : trace.columns()) names.emplace_back(c);
    for (int r = 0; r < trace.samples(); ++r) rows.push_back(NumberArray(trace.values().data() + r * columns, columns));
    j["campaign_id"] = request.campaign_id();
    j["point_index"] = request.point_index();
    j["replicate"] = request.replicate();
    j["source"] = source;
    j["columns"] = std::move(names);
    j["rows"] = std::move(rows);
    std::string error;
    if (!ToJson(j, &out, &error)) throw std::runtime_error(error);
    out += "\n";
  }
  std::fputs(out.c_str(), stdout);
  return JsonValue();  // printed
}

JsonValue Cancel(const ParsedArgs& args) {
  client::RigClient rig = Client(args);
  return CampaignJson(Check(rig.Cancel(RigCampaignId(args, rig))));
}

JsonValue ResultsJson(const v1::CampaignResults& results) {
  JsonValue j;
  j["campaign_id"] = results.campaign_id();
  j["rig_id"] = results.rig_id();
  j["state"] = CampaignStateWord(results.state());
  j["points"] = PointsJson({results.points().begin(), results.points().end()});
  return j;
}

JsonValue Results(const ParsedArgs& args) {
  client::RigClient rig = Client(args);
  return ResultsJson(Check(rig.Results(RigCampaignId(args, rig))));
}

JsonValue Wait(const ParsedArgs& args) {
  client::RigClient c = Client(args);
  const v1::Campaign ended = Check(c.Wait(RigCampaignId(args, c)));
  if (ended.state() != v1::CAMPAIGN_STATE_FINISHED) SetExitCode(1);
  return CampaignJson(ended);
}

JsonValue Watch(const ParsedArgs& args) {
  client::RigClient c = Client(args);
  const std::string id = RigCampaignId(args, c);
  ProgressBar bar(id.substr(0, 12), /*lines=*/true);
  v1::Campaign ended;
  const Status s = c.Watch(id, [&](const v1::CampaignEvent& e) {
    bar.Update(e.runs_done(), e.runs_total());
    if (e.has_campaign_finished()) ended = e.campaign_finished();
    return true;
  });
  if (!s.ok()) Throw(s);
  if (ended.state() != v1::CAMPAIGN_STATE_FINISHED) SetExitCode(1);
  JsonValue j = ResultsJson(Check(c.Results(id)));
  j["message"] = ended.message();
  return j;
}

std::string ResultsText(const JsonValue& result) {
  std::string out = "campaign " + result.at("campaign_id").get_ref<const std::string&>() + ": " +
                    result.at("state").get_ref<const std::string&>() + "\n";
  if (const JsonValue* m = Member(result, "message"); m != nullptr && !m->get_ref<const std::string&>().empty()) {
    out += m->get_ref<const std::string&>() + "\n";
  }
  return out + PointsTable(result);
}

// ---- lab (conelab-labd) ----

JsonValue Strings(const google::protobuf::RepeatedPtrField<std::string>& items) {
  JsonArray out;
  for (const std::string& s : items) out.push_back(s);
  return out;
}

JsonValue Ints(const google::protobuf::RepeatedField<int32_t>& items) {
  JsonArray out;
  for (const int32_t i : items) out.push_back(i);
  return out;
}

JsonValue LabRigJson(const v1::LabRig& r) {
  JsonValue j;
  j["rig_id"] = r.rig_id();
  j["endpoint"] = r.endpoint();
  j["kind"] = r.kind();
  j["health"] = r.health();
  j["state"] = r.state();
  j["campaign_id"] = r.campaign_id();
  j["tags"] = Strings(r.tags());
  j["device"] = Strings(r.device());
  j["version"] = r.version();
  j["servo_rate_hz"] = r.servo_rate_hz();
  j["has_turntable"] = r.has_turntable();
  j["has_hexapod"] = r.has_hexapod();
  j["last_seen_s"] = r.last_seen_s();
  j["error"] = r.error();
  j["admin_state"] = r.admin_state();
  j["admin_reason"] = r.admin_reason();
  j["reserved_by"] = r.reserved_by();
  j["reservation_id"] = r.reservation_id();
  j["last_check_unix_s"] = r.last_check_unix_s();
  j["last_check_passed"] = r.last_check_passed();
  j["last_check"] = r.last_check();
  j["heartbeat_age_s"] = r.heartbeat_age_s();
  j["heartbeats"] = static_cast<int64_t>(r.heartbeats());
  j["device_serial"] = r.device_serial();
  return j;
}

// --tags T,...: each comma-separated tag (an empty one is kept: the server names it).
void AddTags(const std::string& tags, google::protobuf::RepeatedPtrField<std::string>* out) {
  size_t start = 0;
  while (start <= tags.size()) {
    const size_t comma = tags.find(',', start);
    const size_t end = comma == std::string::npos ? tags.size() : comma;
    *out->Add() = tags.substr(start, end - start);
    start = end + 1;
  }
}

JsonValue ReservationJson(const v1::Reservation& r) {
  JsonValue j;
  j["reservation_id"] = r.reservation_id();
  j["rig_id"] = r.rig_id();
  j["holder"] = r.holder();
  j["lease_s"] = r.lease_s();
  j["expires_in_s"] = r.expires_in_s();
  j["active"] = r.active();
  return j;
}

JsonValue LabSetState(const ParsedArgs& args, const std::string& state) {
  v1::SetRigStateRequest request;
  request.set_rig_id(*args.Optional("_"));
  request.set_state(state);
  if (args.Has("reason")) request.set_reason(*args.Optional("reason"));
  return LabRigJson(Check(Lab(args).SetRigState(request)));
}

JsonValue LabDrain(const ParsedArgs& args) { return LabSetState(args, "drain"); }

JsonValue LabHealth(const ParsedArgs& args) {
  if (args.Has("set")) {
    return LabSetState(args, args.Choice("set", {"active", "maintenance", "retired"}, "rig state"));
  }
  const v1::ListRigsResponse response = Check(Lab(args).Rigs());
  for (const v1::LabRig& r : response.rigs()) {
    if (r.rig_id() == *args.Optional("_")) return LabRigJson(r);
  }
  throw UsageError("no rig " + QuoteForMessage(*args.Optional("_")) + " in the lab (see conelab lab rigs)");
}

JsonValue LabReserve(const ParsedArgs& args) {
  v1::ReserveRequest request;
  if (args.Has("rig")) request.set_rig_id(*args.Optional("rig"));
  if (args.Has("tags")) AddTags(*args.Optional("tags"), request.mutable_tags());
  if (!args.Has("rig") && !args.Has("tags")) throw UsageError("give --rig ID or --tags T,...");
  if (args.Has("lease")) request.set_lease_s(args.Number("lease", Range{0, 3600, true, false, "s"}, "lease"));
  if (args.Has("timeout")) request.set_timeout_s(args.Number("timeout", Range{0, 600, false, false, "s"}, "wait for a free rig"));
  return ReservationJson(Check(Lab(args).Reserve(request)));
}

JsonValue LabChecks(const ParsedArgs& args) {
  const v1::ListHealthChecksResponse r = Check(Lab(args).HealthChecks(*args.Optional("_")));
  JsonArray checks;
  for (const v1::HealthCheck& h : r.checks()) {
    JsonValue j;
    j["unix_s"] = h.unix_s();
    j["passed"] = h.passed();
    // null: a quantity the check does not measure (NaN on the wire).
    const auto reading = [](double v) { return std::isnan(v) ? JsonValue(nullptr) : JsonValue(v); };
    j["sensitivity_roll_db"] = reading(h.sensitivity_roll_db());
    j["sensitivity_pitch_db"] = reading(h.sensitivity_pitch_db());
    j["phase_roll_deg"] = reading(h.phase_roll_deg());
    j["phase_pitch_deg"] = reading(h.phase_pitch_deg());
    j["note"] = h.note();
    checks.push_back(std::move(j));
  }
  JsonArray limits;
  for (const v1::ControlLimit& l : r.limits()) {
    JsonValue j;
    j["quantity"] = l.quantity();
    j["spec_limit"] = l.spec_limit();
    j["mean"] = l.mean();
    j["half_width"] = l.half_width();
    j["passed_checks"] = l.passed_checks();
    limits.push_back(std::move(j));
  }
  JsonValue j;
  j["rig_id"] = r.rig_id();
  j["checks"] = std::move(checks);
  j["limits"] = std::move(limits);
  return j;
}

std::string LabChecksTable(const JsonValue& result) {
  std::string out = "health checks of " + result.at("rig_id").get<std::string>() + "\n";
  char line[512];
  std::snprintf(line, sizeof line, "%-20s %-6s %12s %12s %12s %12s  %s\n", "time (UTC)", "passed",
                "S roll dB", "S pitch dB", "phase roll°", "phase pitch°", "note");
  out += line;
  for (const JsonValue& c : result.at("checks")) {
    const std::string when = UtcTimeText(c.at("unix_s").get<double>());
    // "-": a quantity the check does not measure (null in --json).
    const auto cell = [&](const char* key) {
      const JsonValue& v = c.at(key);
      if (!v.is_number() || std::isnan(v.get<double>())) return std::string("-");
      char text[32];
      std::snprintf(text, sizeof text, "%.3e", v.get<double>());
      return std::string(text);
    };
    std::snprintf(line, sizeof line, "%-20s %-6s %12s %12s %12s %12s  %s\n", when.c_str(),
                  c.at("passed").get<bool>() ? "yes" : "NO", cell("sensitivity_roll_db").c_str(),
                  cell("sensitivity_pitch_db").c_str(), cell("phase_roll_deg").c_str(),
                  cell("phase_pitch_deg").c_str(), c.at("note").get_ref<const std::string&>().c_str());
    out += line;
  }
  out += "control chart (specification |x| <= limit; control mean +- 3 sigma of the passed checks)\n";
  for (const JsonValue& l : result.at("limits")) {
    const double half = l.at("half_width").get<double>();
    if (half > 0.0) {
      std::snprintf(line, sizeof line, "  %-12s limit %-8g control %.3e +- %.3e (%d checks)\n",
                    l.at("quantity").get_ref<const std::string&>().c_str(), l.at("spec_limit").get<double>(),
                    l.at("mean").get<double>(), half, static_cast<int>(l.at("passed_checks").get<double>()));
    } else {
      std::snprintf(line, sizeof line, "  %-12s limit %-8g control: after more passed checks (%d so far)\n",
                    l.at("quantity").get_ref<const std::string&>().c_str(), l.at("spec_limit").get<double>(),
                    static_cast<int>(l.at("passed_checks").get<double>()));
    }
    out += line;
  }
  return out;
}

JsonValue LabCheck(const ParsedArgs& args) { return LabRigJson(Check(Lab(args).CheckRig(*args.Optional("_")))); }

JsonValue LabRenew(const ParsedArgs& args) { return ReservationJson(Check(Lab(args).Renew(*args.Optional("_")))); }
JsonValue LabRelease(const ParsedArgs& args) { return ReservationJson(Check(Lab(args).Release(*args.Optional("_")))); }

JsonValue LabRigs(const ParsedArgs& args) {
  const v1::ListRigsResponse response = Check(Lab(args).Rigs());
  JsonArray rigs;
  for (const v1::LabRig& r : response.rigs()) rigs.push_back(LabRigJson(r));
  JsonValue j;
  j["rigs"] = std::move(rigs);
  return j;
}

std::string LabRigsTable(const JsonValue& result) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-16s %-22s %-6s %-12s %-12s %-24s %-14s %s\n", "rig_id",
                "endpoint", "kind", "health", "state", "campaign_id", "admin", "tags");
  out += line;
  for (const JsonValue& r : result.at("rigs")) {
    std::string tags;
    for (const JsonValue& t : r.at("tags")) tags += (tags.empty() ? "" : ",") + t.get<std::string>();
    // The staff's state, and a reservation's holder.
    std::string admin = r.at("admin_state").get<std::string>();
    if (!r.at("reserved_by").get_ref<const std::string&>().empty()) {
      admin += " (" + r.at("reserved_by").get<std::string>() + ")";
    }
    std::snprintf(line, sizeof line, "%-16s %-22s %-6s %-12s %-12s %-24s %-14s %s\n",
                  r.at("rig_id").get_ref<const std::string&>().c_str(),
                  r.at("endpoint").get_ref<const std::string&>().c_str(),
                  r.at("kind").get_ref<const std::string&>().c_str(),
                  r.at("health").get_ref<const std::string&>().c_str(),
                  r.at("state").get_ref<const std::string&>().c_str(),
                  r.at("campaign_id").get_ref<const std::string&>().c_str(), admin.c_str(), tags.c_str());
    out += line;
    if (!r.at("error").get_ref<const std::string&>().empty()) {
      out += "    " + r.at("error").get_ref<const std::string&>() + "\n";
    }
  }
  return out;
}

JsonValue LabCampaignJson(const v1::LabCampaign& c) {
  JsonValue j;
  j["campaign_id"] = c.campaign_id();
  j["state"] = CampaignStateWord(c.state());
  j["name"] = c.name();
  j["priority"] = c.priority();
  j["submitter"] = c.submitter();
  j["rigs"] = Strings(c.capable_rigs());
  j["rig_id"] = c.rig_id();
  j["rig_campaign_id"] = c.rig_campaign_id();
  j["points"] = c.points();
  j["points_done"] = c.points_done();
  j["queue_position"] = c.queue_position();
  j["motion_s"] = c.motion_s();
  j["created_unix_s"] = c.created_unix_s();
  j["started_unix_s"] = c.started_unix_s();
  j["finished_unix_s"] = c.finished_unix_s();
  j["message"] = c.error();
  j["history"] = Strings(c.history());
  j["shards"] = Strings(c.shards());
  j["waiting"] = c.waiting();
  j["eta_s"] = c.eta_s();
  JsonArray attempts;
  for (const v1::LabAttempt& a : c.attempts()) {
    JsonValue aj;
    aj["attempt"] = a.attempt();
    aj["rig_id"] = a.rig_id();
    aj["rig_campaign_id"] = a.rig_campaign_id();
    aj["points"] = Ints(a.points());
    attempts.push_back(std::move(aj));
  }
  j["attempts"] = std::move(attempts);
  return j;
}

JsonValue LabSubmit(const ParsedArgs& args) {
  std::string text, path;
  v1::SubmitLabCampaignRequest request;
  FillSubmission(args, 0, &request, &text, &path);
  if (args.Has("tags")) AddTags(*args.Optional("tags"), request.mutable_tags());
  request.set_shard(args.Flag("shard"));
  if (args.Has("device-serial")) request.set_device_serial(*args.Optional("device-serial"));
  if (args.Has("on-rig-loss")) {
    request.set_on_rig_loss(args.Choice("on-rig-loss", {"requeue", "interrupt"}, "what a rig's loss does") ==
                                    "interrupt"
                                ? v1::RIG_LOSS_POLICY_INTERRUPT
                                : v1::RIG_LOSS_POLICY_REQUEUE);
  }
  StatusOr<v1::SubmitLabCampaignResponse> r = Lab(args).Submit(request);
  if (!r.ok() && !path.empty() && r.status().code() == StatusCode::kInvalidArgument &&
      r.status().message().rfind("points[", 0) == 0) {
    Throw(Status(r.status().code(), "--spec: " + LocateFieldError(r.status(), text, path).message()));
  }
  const v1::SubmitLabCampaignResponse response = Check(std::move(r));
  JsonValue j;
  j["campaign_id"] = response.campaign_id();
  j["created"] = response.created();
  j["rigs"] = Strings(response.rigs());
  j["queue_position"] = response.queue_position();
  JsonArray parts;
  for (const v1::LabPart& p : response.parts()) {
    JsonValue part;
    part["rigs"] = Strings(p.rigs());
    part["points"] = Ints(p.points());
    parts.push_back(std::move(part));
  }
  j["parts"] = std::move(parts);
  j["warning"] = response.warning();
  if (!response.warning().empty()) std::fprintf(stderr, "conelab: warning: %s\n", response.warning().c_str());
  return j;
}

JsonValue LabList(const ParsedArgs& args) {
  const v1::ListLabCampaignsResponse response = Check(Lab(args).List());
  JsonArray campaigns;
  for (const v1::LabCampaign& c : response.campaigns()) campaigns.push_back(LabCampaignJson(c));
  JsonValue j;
  j["campaigns"] = std::move(campaigns);
  return j;
}

std::string LabListTable(const JsonValue& result) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-22s %-10s %4s %9s %8s %-16s %-12s %s\n", "campaign_id", "state",
                "prio", "points", "eta", "rig_id", "submitter", "name");
  out += line;
  for (const JsonValue& c : result.at("campaigns")) {
    char points[32], eta[32] = "-";
    std::snprintf(points, sizeof points, "%d/%d", static_cast<int>(c.at("points_done").get<double>()),
                  static_cast<int>(c.at("points").get<double>()));
    // Open campaigns: the expected time to their end (?: no capable rig in service).
    const std::string& state = c.at("state").get_ref<const std::string&>();
    if (state == "queued" || state == "running") {
      const double eta_s = c.at("eta_s").get<double>();
      if (eta_s < 0.0) {
        std::snprintf(eta, sizeof eta, "?");
      } else {
        std::snprintf(eta, sizeof eta, "%.0fs", std::ceil(eta_s));
      }
    }
    std::snprintf(line, sizeof line, "%-22s %-10s %4d %9s %8s %-16s %-12s %s\n",
                  c.at("campaign_id").get_ref<const std::string&>().c_str(), state.c_str(),
                  static_cast<int>(c.at("priority").get<double>()), points, eta,
                  c.at("rig_id").get_ref<const std::string&>().c_str(),
                  c.at("submitter").get_ref<const std::string&>().c_str(),
                  c.at("name").get_ref<const std::string&>().c_str());
    out += line;
  }
  return out;
}

JsonValue LabShow(const ParsedArgs& args) {
  client::LabClient lab = Lab(args);
  return LabCampaignJson(Check(lab.Get(LabCampaignId(args, lab))));
}
JsonValue LabCancel(const ParsedArgs& args) {
  client::LabClient lab = Lab(args);
  return LabCampaignJson(Check(lab.Cancel(LabCampaignId(args, lab))));
}

JsonValue LabResultsJson(const v1::LabCampaignResults& results) {
  JsonValue j;
  j["campaign_id"] = results.campaign_id();
  j["state"] = CampaignStateWord(results.state());
  j["points"] = PointsJson({results.points().begin(), results.points().end()});
  return j;
}

JsonValue LabResults(const ParsedArgs& args) {
  client::LabClient lab = Lab(args);
  return LabResultsJson(Check(lab.Results(LabCampaignId(args, lab))));
}

JsonValue LabWait(const ParsedArgs& args) {
  client::LabClient lab = Lab(args);
  const v1::LabCampaign ended = Check(lab.Wait(LabCampaignId(args, lab)));
  if (ended.state() != v1::CAMPAIGN_STATE_FINISHED) SetExitCode(1);
  return LabCampaignJson(ended);
}

JsonValue LabWatch(const ParsedArgs& args) {
  client::LabClient lab = Lab(args);
  const std::string id = LabCampaignId(args, lab);
  ProgressBar bar(id.substr(0, 12), /*lines=*/true);
  const v1::LabCampaign ended = Check(lab.Wait(id, [&](const v1::LabCampaign& c) {
    bar.Update(c.points_done(), c.points());
  }));
  if (ended.state() != v1::CAMPAIGN_STATE_FINISHED) SetExitCode(1);
  JsonValue j = LabResultsJson(Check(lab.Results(id)));
  j["message"] = ended.error();
  return j;
}

std::vector<CommandSpec> LabCommands() {
  const OptionSpec server{"server", "HOST:PORT", "the lab server (default $CONELAB_LAB_SERVER, else 127.0.0.1:50061)"};
  const OptionSpec json = JsonOption();
  std::vector<CommandSpec> c;
  c.push_back({"lab rigs", "the lab's rigs: kind, health, what they run, tags", {server, json},
               LabRigs, "", LabRigsTable});
  c.push_back({"lab submit",
               "admit a campaign to the rigs that can run it and queue it for the lab; prints "
               "its id and those rigs",
               {{"preset", "NAME", "paper-classical | paper-attitude | paper-dual | paper-turntable"},
                {"spec", "FILE", "campaign file (JSON of conelab.v1.CampaignSpec)"},
                {"replicates", "N", "replicates of every point, in [1, 100]"},
                {"freqs", "LIST", "keep only the points at these frequencies [Hz]"},
                DeviceOption(), SeedOption(),
                {"tags", "T,...", "only rigs carrying every one of these tags"},
                {"device-serial", "S", "only rigs with this inclinometer mounted (lab rigs shows each one's)"},
                {"on-rig-loss", "POLICY", "a rig lost mid-campaign: requeue (default: its unfinished points run on another rig) | interrupt (it ends interrupted, finished points kept)"},
                {"shard", "", "spread the points over the capable rigs (one shard each, balanced by motion time; the same numbers as one rig)"},
                {"pacing", "MODE", "realtime (wall-clock speed, as a physical rig) | fast"},
                {"priority", "N", "higher runs first, in [0, 100] (default 50)"},
                {"request-id", "ID", "client-chosen id: resubmitting it returns the same campaign"},
                server, json},
               LabSubmit, "", [](const JsonValue& r) {
                 std::string rigs;
                 for (const JsonValue& id : r.at("rigs")) rigs += (rigs.empty() ? "" : ", ") + id.get<std::string>();
                 return r.at("campaign_id").get_ref<const std::string&>() + " (rigs: " + rigs + ")\n";
               }});
  c.push_back({"lab list", "the lab's campaigns in submission order", {server, json}, LabList, "",
               LabListTable});
  c.push_back({"lab show", "one lab campaign: state, rig, progress, queue position", {server, json},
               LabShow, "ID"});
  c.push_back({"lab watch", "follow a lab campaign with a progress bar on stderr, then print its "
                            "results (exit 1 unless it finished)",
               {server, json}, LabWatch, "ID", ResultsText});
  c.push_back({"lab wait", "block until a lab campaign ends; exit 1 unless it finished",
               {server, json}, LabWait, "ID"});
  c.push_back({"lab cancel", "remove a queued lab campaign, or stop it on its rig",
               {server, json}, LabCancel, "ID"});
  c.push_back({"lab results", "the points the lab has pulled from its rigs, each with its rig_id, "
                              "as `campaign results --json` prints them",
               {server, json}, LabResults, "ID", ResultsText});
  const OptionSpec reason{"reason", "TEXT", "why (shown with the rig)"};
  c.push_back({"lab drain", "let a rig finish what it runs and give it nothing new (operator; "
                            "`lab health RIG --set active` ends it)",
               {reason, server, json}, LabDrain, "RIG"});
  c.push_back({"lab health", "one rig's health and state; --set takes it out of service or back "
                             "(maintenance | retired | active: admin)",
               {{"set", "STATE", "active | maintenance | retired"}, reason, server, json}, LabHealth,
               "RIG"});
  c.push_back({"lab reserve", "reserve a rig for manual work: the queue skips it until the lease "
                              "lapses (renew it with `lab renew`) or it is released",
               {{"rig", "ID", "this rig"}, {"tags", "T,...", "or any rig carrying these tags"},
                {"lease", "S", "lease [s], in (0, 3600] (default 60)"},
                {"timeout", "S", "wait this long for a free rig [s], in [0, 600] (default 0)"},
                server, json},
               LabReserve});
  c.push_back({"lab checks", "a rig's health checks and its control chart", {server, json}, LabChecks,
               "RIG", LabChecksTable});
  c.push_back({"lab check", "queue a health check of a rig now (operator; e.g. after a repair: a "
                            "bad rig is back once it passes)",
               {server, json}, LabCheck, "RIG"});
  c.push_back({"lab renew", "extend a reservation by its lease", {server, json}, LabRenew, "ID"});
  c.push_back({"lab release", "end a reservation: the rig returns to the queue", {server, json},
               LabRelease, "ID"});
  for (CommandSpec& command : c) {
    for (const OptionSpec& o : ConnectionOptions()) command.options.push_back(o);
  }
  return c;
}

// ---- stream ----

JsonValue Vector(const double* v, int n) { return NumberArray(v, n); }

JsonValue SampleJson(dds::Topic topic, const void* data) {
  JsonValue j;
  auto header = [&](const auto& s) {
    j["rig_id"] = s.rig_id;
    j["campaign_id"] = s.campaign_id;
    j["point_index"] = static_cast<int>(s.point_index);
    j["stamp_ns"] = static_cast<int64_t>(s.stamp_ns);
  };
  switch (topic) {
    case dds::Topic::kPose: {
      const auto& s = *static_cast<const conelab_dds_PoseSample*>(data);
      header(s);
      j["t_s"] = static_cast<double>(s.t_ns) * 1e-9;
      j["commanded_position_m"] = Vector(s.commanded_position_m, 3);
      j["commanded_quaternion"] = Vector(s.commanded_quaternion, 4);
      j["actual_position_m"] = Vector(s.actual_position_m, 3);
      j["actual_quaternion"] = Vector(s.actual_quaternion, 4);
      break;
    }
    case dds::Topic::kLegs: {
      const auto& s = *static_cast<const conelab_dds_LegSample*>(data);
      header(s);
      j["t_s"] = static_cast<double>(s.t_ns) * 1e-9;
      j["commanded_m"] = Vector(s.commanded_m, 6);
      j["measured_m"] = Vector(s.measured_m, 6);
      break;
    }
    case dds::Topic::kTilt: {
      const auto& s = *static_cast<const conelab_dds_TiltSample*>(data);
      header(s);
      j["t_s"] = static_cast<double>(s.t_ns) * 1e-9;
      j["roll_deg"] = RadToDeg(s.roll_rad);
      j["pitch_deg"] = RadToDeg(s.pitch_rad);
      j["true_roll_deg"] = RadToDeg(s.true_roll_rad);
      j["true_pitch_deg"] = RadToDeg(s.true_pitch_rad);
      break;
    }
    case dds::Topic::kEvents: {
      const auto& s = *static_cast<const conelab_dds_Event*>(data);
      header(s);
      j["kind"] = s.kind;
      j["detail"] = s.detail;
      break;
    }
    case dds::Topic::kImu: {
      const auto& s = *static_cast<const conelab_dds_ImuSample*>(data);
      header(s);
      j["t_s"] = static_cast<double>(s.t_ns) * 1e-9;
      j["specific_force_m_s2"] = Vector(s.specific_force_m_s2, 3);
      j["angular_rate_rad_s"] = Vector(s.angular_rate_rad_s, 3);
      break;
    }
    case dds::Topic::kStatus: {
      const auto& s = *static_cast<const conelab_dds_RigStatus*>(data);
      j["rig_id"] = s.rig_id;
      j["stamp_ns"] = static_cast<int64_t>(s.stamp_ns);
      j["state"] = s.state;
      j["campaign_id"] = s.campaign_id;
      j["point_index"] = static_cast<int>(s.point_index);
      j["faults"] = static_cast<int64_t>(s.faults);
      j["samples_dropped"] = static_cast<int64_t>(s.samples_dropped);
      break;
    }
  }
  return j;
}

// The rig id of a sample of `topic` (every conelab type leads with it).
std::string RigOf(dds::Topic topic, const void* data) {
  switch (topic) {
    case dds::Topic::kPose: return static_cast<const conelab_dds_PoseSample*>(data)->rig_id;
    case dds::Topic::kLegs: return static_cast<const conelab_dds_LegSample*>(data)->rig_id;
    case dds::Topic::kTilt: return static_cast<const conelab_dds_TiltSample*>(data)->rig_id;
    case dds::Topic::kEvents: return static_cast<const conelab_dds_Event*>(data)->rig_id;
    case dds::Topic::kStatus: return static_cast<const conelab_dds_RigStatus*>(data)->rig_id;
    case dds::Topic::kImu: return static_cast<const conelab_dds_ImuSample*>(data)->rig_id;
  }
  return "";
}

// `stream --list` / `stream --rate`: every conelab topic (or --topic's) read for --timeout
// seconds (default 2), its samples counted per rig: which are live, at what rate (as `ros2
// topic list` / `ros2 topic hz`). Reliable topics keep history (events, status): their first
// samples may be older than the window.
JsonValue StreamSurvey(const ParsedArgs& args, const std::vector<dds::Topic>& topics, uint32_t domain,
                       const std::string& config, dds::Naming naming) {
  const double seconds = args.NumberOr("timeout", Range{0, 3600, true, false, "s"}, 2.0);
  StatusOr<std::unique_ptr<dds::Participant>> participant = dds::Participant::Create(domain, config, naming);
  if (!participant.ok()) throw std::runtime_error(participant.status().message());
  std::vector<dds::Entity> readers;
  for (const dds::Topic t : topics) {
    StatusOr<dds::Entity> reader = (*participant)->CreateReader(t);
    if (!reader.ok()) throw std::runtime_error(reader.status().message());
    readers.push_back(std::move(*reader));
  }
  std::vector<std::map<std::string, int64_t>> counts(topics.size());
  void* samples[64] = {nullptr};
  dds_sample_info_t infos[64];
  const auto start = std::chrono::steady_clock::now();
  double elapsed = 0.0;
  while ((elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()) < seconds) {
    bool any = false;
    for (size_t k = 0; k < topics.size(); ++k) {
      const int32_t n = dds_take(readers[k].get(), samples, infos, 64, 64);
      if (n <= 0) continue;
      any = true;
      for (int32_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) ++counts[k][RigOf(topics[k], samples[i])];
      }
      dds_return_loan(readers[k].get(), samples, n);
    }
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  JsonArray out;
  for (size_t k = 0; k < topics.size(); ++k) {
    int64_t total = 0;
    JsonArray rigs;
    for (const auto& [rig, n] : counts[k]) {
      JsonValue r;
      r["rig_id"] = rig;
      r["samples"] = n;
      r["rate_hz"] = static_cast<double>(n) / elapsed;
      rigs.push_back(std::move(r));
      total += n;
    }
    JsonValue t;
    t["topic"] = std::string(dds::TopicName(topics[k], naming));
    t["samples"] = total;
    t["rate_hz"] = static_cast<double>(total) / elapsed;
    t["live"] = total > 0;
    t["rigs"] = std::move(rigs);
    out.push_back(std::move(t));
  }
  JsonValue j;
  j["seconds"] = elapsed;
  j["dds_domain"] = static_cast<int>(domain);
  j["topics"] = std::move(out);
  return j;
}

std::string StreamSurveyText(const JsonValue& j) {
  TextTable table;
  table.AddColumn("topic", TextTable::Align::kLeft);
  table.AddColumn("samples");
  table.AddColumn("rate [Hz]");
  table.AddColumn("rigs (rate [Hz])", TextTable::Align::kLeft);
  for (const JsonValue& t : j.at("topics")) {
    std::string rigs;
    for (const JsonValue& r : t.at("rigs")) {
      rigs += (rigs.empty() ? "" : ", ") + r.at("rig_id").get<std::string>() + " (" +
              FormatFixed(r.at("rate_hz").get<double>(), 1) + ")";
    }
    table.AddRow({t.at("topic").get<std::string>(), std::to_string(t.at("samples").get<int64_t>()),
                  FormatFixed(t.at("rate_hz").get<double>(), 1), rigs.empty() ? "(silent)" : rigs});
  }
  return table.Render() + "(" + FormatFixed(j.at("seconds").get<double>(), 1) + " s on DDS domain " +
         std::to_string(j.at("dds_domain").get<int64_t>()) + ")\n";
}

// What to try when nothing arrived: a rig may name its streams the other way (dds.ros2_names).
const char* NamingHint(dds::Naming naming) {
  return naming == dds::Naming::kRos2
             ? "conelab: stream: nothing under ROS 2's names; a rig with conelab's own (the default) needs no --ros2-names\n"
             : "conelab: stream: nothing under conelab's names; a rig with \"dds\": {\"ros2_names\": true} needs --ros2-names\n";
}

// A survey printed as JSON (--json) or as its table; the command prints nothing more.
JsonValue PrintSurvey(const ParsedArgs& args, const JsonValue& survey, dds::Naming naming) {
  std::string line, error;
  if (args.Flag("json")) {
    if (!ToJson(survey, &line, &error)) throw std::runtime_error(error);
    line += "\n";
  } else {
    line = StreamSurveyText(survey);
    bool any = false;
    for (const JsonValue& t : survey.at("topics")) any = any || t.at("live").get<bool>();
    if (!any) std::fputs(NamingHint(naming), stderr);
  }
  std::fputs(line.c_str(), stdout);
  return JsonValue();
}

JsonValue Stream(const ParsedArgs& args) {
  const auto domain = static_cast<uint32_t>(args.NumberOr("dds-domain", Range{0, 232, false, false, ""}, 0));
  std::string config;
  if (args.Has("dds-config")) config = "file://" + *args.Optional("dds-config");
  // A topic named as ROS 2 names it (/conelab/tilt, rt/conelab/tilt) implies --ros2-names.
  dds::Naming naming = args.Flag("ros2-names") ? dds::Naming::kRos2 : dds::Naming::kConelab;
  StatusOr<dds::Topic> topic = NotFound("");
  if (args.Has("topic")) topic = dds::TopicFromName(*args.Optional("topic"), &naming);
  if (args.Flag("list")) {
    args.Forbid("topic", "--list surveys every topic");
    args.Forbid("rate", "--list gives every topic's rate");
    args.Forbid("count", "--list counts for --timeout seconds");
    std::vector<dds::Topic> all = {dds::Topic::kPose, dds::Topic::kLegs, dds::Topic::kTilt,
                                   dds::Topic::kEvents, dds::Topic::kStatus, dds::Topic::kImu};
    return PrintSurvey(args, StreamSurvey(args, all, domain, config, naming), naming);
  }
  (void)args.Required("topic", "pose|legs|tilt|events|status|imu");
  if (!topic.ok()) throw UsageError("--topic: " + topic.status().message());
  if (args.Flag("rate")) {
    args.Forbid("count", "--rate counts for --timeout seconds");
    return PrintSurvey(args, StreamSurvey(args, {*topic}, domain, config, naming), naming);
  }
  const long count = args.Has("count")
                         ? std::lround(args.Number("count", Range{1, 1e9, false, false, ""}, "samples"))
                         : -1;
  const double timeout_s = args.NumberOr("timeout", Range{0, 1e6, true, false, "s"}, 0.0);
  StatusOr<std::unique_ptr<dds::Participant>> participant = dds::Participant::Create(domain, config, naming);
  if (!participant.ok()) throw std::runtime_error(participant.status().message());
  StatusOr<dds::Entity> reader = (*participant)->CreateReader(*topic);
  if (!reader.ok()) throw std::runtime_error(reader.status().message());
  const bool json = args.Flag("json");
  const auto start = std::chrono::steady_clock::now();
  long seen = 0;
  void* samples[64] = {nullptr};
  dds_sample_info_t infos[64];
  while (count < 0 || seen < count) {
    if (timeout_s > 0 && std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > timeout_s) {
      if (count >= 0 && seen < count) {  // as --help says: exit 1, and say why
        std::fprintf(stderr, "conelab: stream: %ld of %ld samples within the %s s timeout\n",
                     seen, count, FormatNumber(timeout_s).c_str());
        if (seen == 0) std::fputs(NamingHint(naming), stderr);
        SetExitCode(1);
      }
      break;
    }
    const int32_t n = dds_take(reader->get(), samples, infos, 64, 64);
    if (n <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    for (int32_t i = 0; i < n && (count < 0 || seen < count); ++i) {
      if (!infos[i].valid_data) continue;
      const JsonValue sample = SampleJson(*topic, samples[i]);
      std::string line, error;
      if (json) {
        (void)ToJson(sample, &line, &error);
      } else {
        line = ToText(sample);
        for (char& c : line) c = c == '\n' ? ' ' : c;
      }
      std::fputs((line + "\n").c_str(), stdout);
      ++seen;
    }
    std::fflush(stdout);
    dds_return_loan(reader->get(), samples, n);
  }
  // Why it stopped, on stderr (stdout holds the samples).
  if (count >= 0 && seen >= count) {
    std::fprintf(stderr, "conelab: stream: %ld sample%s (--count reached)\n", seen, seen == 1 ? "" : "s");
  }
  return JsonValue();  // printed as it went
}

// `token new`: a fresh bearer token and the config entry (its hash) that accepts it.
JsonValue TokenNew(const ParsedArgs& args) {
  const std::string name = args.Required("name", "the token holder's name");
  const std::string role_name = args.Choice("role", {"viewer", "operator", "admin"}, "role");
  const v1::Role role = *auth::ParseRole(role_name);
  StatusOr<std::string> token = auth::NewToken();
  if (!token.ok()) throw std::runtime_error(token.status().message());
  JsonValue entry;
  entry["name"] = name;
  entry["role"] = v1::Role_Name(role);
  entry["sha256_hex"] = auth::Sha256Hex(*token);
  JsonValue j;
  j["token"] = *token;
  j["entry"] = std::move(entry);
  return j;
}

std::string TokenNewText(const JsonValue& j) {
  // The entry as JSON (a name may hold a quote): what the config's `tokens` list takes.
  std::string entry, error;
  (void)ToJson(j.at("entry"), &entry, &error);
  return "token (give it to its holder; it is shown once): " +
         j.at("token").get_ref<const std::string&>() + "\nconfig entry for `tokens`: " + entry + "\n";
}

JsonValue WhoAmI(const ParsedArgs& args) {
  const v1::WhoAmIResponse who = Check(Client(args).WhoAmI());
  JsonValue j;
  j["name"] = who.name();
  j["role"] = who.role();
  return j;
}

}  // namespace

std::vector<CommandSpec> ServerCommands() {
  const OptionSpec server = ServerOption(), json = JsonOption();
  std::vector<CommandSpec> c;
  c.push_back({"rig info", "the rig server's identity, limits, envelope, device profiles, queue "
                           "and latched fault",
               {server, json}, RigInfo});
  c.push_back({"rig reset", "clear a latched fault (the watchdog stopped a run) so queued "
                            "campaigns resume",
               {server, json}, RigReset});
  c.push_back({"campaign submit",
               "validate and queue a campaign on the rig server; prints its id",
               {{"preset", "NAME", "paper-classical | paper-attitude | paper-dual | paper-turntable"},
                {"spec", "FILE", "campaign file (JSON of conelab.v1.CampaignSpec)"},
                {"replicates", "N", "replicates of every point, in [1, 100]"},
                {"freqs", "LIST", "keep only the points at these frequencies [Hz]"},
                DeviceOption(), SeedOption(),
                {"pacing", "MODE", "realtime (wall-clock speed, as a physical rig) | fast"},
                {"priority", "N", "higher runs first among queued campaigns, in [-100, 100] (above 50: admin)"},
                {"request-id", "ID", "client-chosen id: resubmitting it returns the same campaign"},
                server, json},
               Submit, "", [](const JsonValue& r) { return r.at("campaign_id").get_ref<const std::string&>() + "\n"; }});
  c.push_back({"campaign list", "campaigns on the rig server, newest first",
               {{"state", "STATE", "queued | running | finished | cancelled | failed | interrupted"},
                {"name", "TEXT", "only campaigns whose name contains TEXT"},
                {"submitter", "NAME", "only this submitter's campaigns"},
                {"device", "PROFILE", "only campaigns of this device profile (bw-vg500, ...)"},
                {"device-serial", "S", "only campaigns run with this inclinometer mounted"},
                {"after", "TIME", "only campaigns submitted at or after TIME (UTC): YYYY-MM-DDTHH:MM:SSZ, YYYY-MM-DD HH:MM:SS or YYYY-MM-DD"},
                {"before", "TIME", "only campaigns submitted before TIME (UTC), in the same forms"},
                {"limit", "N", "campaigns per page, in [1, 1000] (default 50)"},
                {"page-token", "TOKEN", "the next page, as a previous list printed"}, server, json},
               List, "", ListTable});
  c.push_back({"campaign show", "one campaign: state, progress, times, message", {server, json},
               Show, "ID"});
  c.push_back({"campaign trace", "one run's stored trace as CSV (a header row of names with units) or JSON",
               {{"point", "N", "the point's index in the campaign"},
                {"replicate", "R", "the replicate (default 0)"},
                {"source", "S", "platform (the commanded and actual pose and legs, default) | device (its tilt; also: tilt)"},
                {"decimation", "N", "every Nth stored sample (default all)"},
                {"format", "F", "csv (default) | json ({\"columns\", \"rows\"})"}, server, json},
               Trace, "ID"});
  c.push_back({"campaign watch", "follow a campaign with a progress bar on stderr, then print its "
                                 "results (exit 1 unless it finished)",
               {server, json}, Watch, "ID", ResultsText});
  c.push_back({"campaign wait", "block until a campaign ends; exit 1 unless it finished",
               {server, json}, Wait, "ID"});
  c.push_back({"campaign cancel", "stop a queued or running campaign (the platform ramps home; "
                                  "finished points are kept)",
               {server, json}, Cancel, "ID"});
  c.push_back({"campaign results", "per point and axis the replicate means and std, as `conelab "
                                   "sweep --json` prints them",
               {server, json}, Results, "ID", ResultsText});
  c.push_back({"rig whoami", "who this client is to the server: the token's name and role",
               {server, json}, WhoAmI});
  // Every command that calls the server takes the connection options.
  for (CommandSpec& command : c) {
    for (const OptionSpec& o : ConnectionOptions()) command.options.push_back(o);
  }
  for (CommandSpec& command : LabCommands()) c.push_back(std::move(command));
  c.push_back({"token new", "make a bearer token and print it with the config entry (its SHA-256) "
                            "that makes the server accept it",
               {{"name", "NAME", "who holds it (recorded as the submitter of its campaigns)"},
                {"role", "ROLE", "viewer | operator | admin"}, json},
               TokenNew, "", TokenNewText});
  c.push_back({"stream", "subscribe to a live DDS stream of the rig and print its samples, one a "
                         "line (one JSON object a line with --json)",
               {{"topic", "NAME", "pose | legs | tilt | events | status | imu (raw IMU: rigd --raw-imu on)"},
                {"count", "N", "stop after N samples (default: run until interrupted)"},
                {"timeout", "S", "stop after S seconds [s]; exit 1 if --count was not reached (--list, --rate: "
                                 "the time they count for, default 2 s)"},
                {"list", "", "the conelab topics that are live, with their sample rates per rig (as ros2 topic list)"},
                {"rate", "", "--topic's sample rate per rig over --timeout (as ros2 topic hz)"},
                {"dds-domain", "N", "DDS domain id, in [0, 232] (default 0)"},
                {"dds-config", "FILE", "Cyclone DDS XML (default: loopback only)"},
                {"ros2-names", "", "the rig publishes with ROS 2's names (its config dds.ros2_names): "
                                   "topics rt/conelab/..., types conelab_msgs::msg::dds_::..._"},
                json},
               Stream});
  return c;
}

}  // namespace conelab::cli
