#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "clients/cpp/cli/commands.h"
#include "clients/cpp/cli/progress_bar.h"
#include "core/math/units.h"
#include "rig/plan.h"
#include "proto/convert/json_message.h"
#include "proto/convert/results_convert.h"
#include "rig/twin/twin_rig.h"
#include "clients/cpp/cli/results_json.h"

namespace conelab::cli {
namespace {

int ParseJobs(const ParsedArgs& args) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!args.Has("jobs")) return hardware;
  return static_cast<int>(args.WholeNumber("jobs", Range{1, 256, false, false, ""}, "worker threads"));
}

}  // namespace

std::vector<double> ParseFrequencyList(const std::string& text) {
  std::vector<double> freqs;
  size_t start = 0;
  while (true) {
    const size_t comma = text.find(',', start);
    const std::optional<double> f = ParseFiniteDouble(
        std::string_view(text).substr(start, comma == std::string::npos ? std::string::npos
                                                                        : comma - start));
    if (!f || !(*f > 0.0)) {
      throw UsageError("--freqs expects comma-separated frequencies > 0 Hz, got '" + text + "'");
    }
    freqs.push_back(*f);
    if (comma == std::string::npos) return freqs;
    start = comma + 1;
  }
}

// --replicates, --freqs, --device and --seed applied to a campaign.
void ApplyOverrides(const ParsedArgs& args, v1::CampaignSpec* spec) {
  CampaignOverrides o;
  if (args.Has("replicates")) {
    o.replicates = static_cast<int>(args.WholeNumber(
        "replicates", Range{1, kMaxReplicates, false, false, ""}, "replicates of every point"));
  }
  if (args.Has("freqs")) o.freqs_hz = ParseFrequencyList(*args.Optional("freqs"));
  if (args.Has("device")) o.device = ParseDevice(args, "").name;
  if (args.Has("seed")) o.seed = ParseSeed(args);
  // The only override the campaign itself can refuse: a frequency none of its points has.
  if (const Status applied = conelab::ApplyOverrides(o, spec); !applied.ok()) {
    throw UsageError("--" + applied.message());
  }
}

// The campaign of --preset NAME | --spec FILE with the overrides; *source_text and *source_path
// keep the file so validation errors can name its line.
v1::CampaignSpec CampaignFromArgs(const ParsedArgs& args, std::string* source_text,
                                  std::string* source_path) {
  if (args.Has("preset") == args.Has("spec")) {
    throw UsageError("give exactly one of --preset NAME and --spec FILE");
  }
  v1::CampaignSpec spec;
  if (args.Has("preset")) {
    StatusOr<v1::CampaignSpec> preset = PresetCampaign(*args.Optional("preset"));
    if (!preset.ok()) throw UsageError("--preset: " + preset.status().message());
    spec = *std::move(preset);
  } else {
    *source_path = *args.Optional("spec");
    StatusOr<std::string> text = ReadTextFile(*source_path);
    if (!text.ok()) throw UsageError("--spec: " + text.status().message());
    *source_text = *text;
    const Status parsed = ParseJsonMessage(*source_text, *source_path, &spec);
    if (!parsed.ok()) throw UsageError("--spec: " + parsed.message());
  }
  ApplyOverrides(args, &spec);
  return spec;
}

// Runs a campaign and returns its "points" array in the sweep JSON shape.
JsonArray RunCampaignPoints(const v1::CampaignSpec& spec, const StewartGeometry& geometry,
                                   int jobs, const std::string& label,
                                   const std::string& source_text = "",
                                   const std::string& source_path = "") {
  rig::TwinOptions twin_options;
  twin_options.geometry = geometry;
  rig::TwinRig twin(twin_options);
  StatusOr<rig::Campaign> campaign = PlanCampaign(spec, twin.Capabilities());
  if (!campaign.ok()) {
    if (source_path.empty()) throw UsageError(campaign.status().message());
    throw UsageError("--spec: " +
                     LocateFieldError(campaign.status(), source_text, source_path).message());
  }
  ProgressBar bar(label);
  const StatusOr<rig::CampaignResult> result = rig::RunCampaign(
      twin, *campaign, jobs,
      [&](const rig::CampaignProgress& p) { bar.Update(p.runs_done, p.runs_total); });
  if (!result.ok()) throw std::runtime_error(result.status().ToString());
  std::vector<v1::PointResult> points;
  for (size_t i = 0; i < campaign->points.size(); ++i) {
    v1::PointResult p = PointHeaderMessage(static_cast<int>(i), campaign->points[i].point);
    p.set_filter_time_constant_s(rig::FilterTimeConstantOf(campaign->points[i].device));
    for (size_t r = 0; r < result->results[i].size(); ++r) {
      const rig::PointResult& run = result->results[i][r];
      if (run.roll) *p.add_runs() = AxisResultMessage("roll", static_cast<int>(r), *run.roll);
      if (run.pitch) *p.add_runs() = AxisResultMessage("pitch", static_cast<int>(r), *run.pitch);
    }
    SummarizePoint(&p);
    points.push_back(std::move(p));
  }
  return PointsJson(points);
}

namespace {

JsonValue Sweep(const ParsedArgs& args) {
  const StewartGeometry geometry = LoadGeometry(args);
  std::string text, path;
  const v1::CampaignSpec spec = CampaignFromArgs(args, &text, &path);
  JsonValue out;
  out["points"] = RunCampaignPoints(spec, geometry, ParseJobs(args), "sweep", text, path);
  return out;
}

// An axis's `key` (sensitivity_db, sensitivity_u_db) of a point; NaN without that axis.
double AxisValue(const JsonValue& point, const char* axis, const char* key = "sensitivity_db") {
  const JsonValue* a = Member(point.at("axes"), axis);
  return a == nullptr ? std::nan("") : a->at(key).get<double>();
}

JsonValue Compare(const ParsedArgs& args) {
  const StewartGeometry geometry = LoadGeometry(args);
  v1::CampaignSpec cone = *PresetCampaign("paper-classical");
  v1::CampaignSpec table = *PresetCampaign("paper-turntable");
  ApplyOverrides(args, &cone);
  ApplyOverrides(args, &table);
  const int jobs = ParseJobs(args);
  const JsonArray cone_points = RunCampaignPoints(cone, geometry, jobs, "cone");
  const JsonArray table_points = RunCampaignPoints(table, geometry, jobs, "turntable");
  JsonArray points;
  for (const JsonValue& c : cone_points) {
    const double f = c.at("freq_hz").get<double>();
    double table_roll = std::nan(""), table_pitch = std::nan("");
    double table_settle_s = std::nan(""), table_window_s = std::nan("");
    double table_roll_u = std::nan(""), table_pitch_u = std::nan("");
    for (const JsonValue& t : table_points) {
      if (std::fabs(t.at("freq_hz").get<double>() - f) > 1e-9) continue;
      if (t.at("axis").get_ref<const std::string&>() == "roll") {
        table_roll = AxisValue(t, "roll");
        table_roll_u = AxisValue(t, "roll", "sensitivity_u_db");
      }
      if (t.at("axis").get_ref<const std::string&>() == "pitch") {
        table_pitch = AxisValue(t, "pitch");
        table_pitch_u = AxisValue(t, "pitch", "sensitivity_u_db");
      }
      table_settle_s = t.at("settle_s").get<double>();
      table_window_s = t.at("window_s").get<double>();
    }
    const double cone_roll = AxisValue(c, "roll"), cone_pitch = AxisValue(c, "pitch");
    const double cone_roll_u = AxisValue(c, "roll", "sensitivity_u_db");
    const double cone_pitch_u = AxisValue(c, "pitch", "sensitivity_u_db");
    JsonValue p;
    p["freq_hz"] = f;
    p["roll_deviation_db"] = cone_roll - table_roll;
    p["pitch_deviation_db"] = cone_pitch - table_pitch;
    // Standard uncertainties (k = 1): the two measurements' are independent.
    p["roll_deviation_u_db"] = std::hypot(cone_roll_u, table_roll_u);
    p["pitch_deviation_u_db"] = std::hypot(cone_pitch_u, table_pitch_u);
    p["cone_roll_sensitivity_u_db"] = cone_roll_u;
    p["cone_pitch_sensitivity_u_db"] = cone_pitch_u;
    p["table_roll_sensitivity_u_db"] = table_roll_u;
    p["table_pitch_sensitivity_u_db"] = table_pitch_u;
    p["cone_angle_deg"] = c.at("cone_angle_deg").get<double>();
    p["cone_roll_sensitivity_db"] = cone_roll;
    p["cone_pitch_sensitivity_db"] = cone_pitch;
    p["table_roll_sensitivity_db"] = table_roll;
    p["table_pitch_sensitivity_db"] = table_pitch;
    // The drift protocol of the cone's point and of the swings'.
    p["settle_s"] = c.at("settle_s").get<double>();
    p["window_s"] = c.at("window_s").get<double>();
    p["table_settle_s"] = table_settle_s;
    p["table_window_s"] = table_window_s;
    points.push_back(std::move(p));
  }
  JsonValue out;
  out["points"] = std::move(points);
  return out;
}

std::string CompareTable(const JsonValue& result) {
  std::string out =
      "  f Hz   roll dev dB       u  pitch dev dB       u   (S cone - S turntable; u: k = 1)\n";
  char line[160];
  for (const JsonValue& p : result.at("points")) {
    std::snprintf(line, sizeof line, "%6.2f  %11.4f  %6.4f  %12.4f  %6.4f\n",
                  p.at("freq_hz").get<double>(), p.at("roll_deviation_db").get<double>(),
                  p.at("roll_deviation_u_db").get<double>(), p.at("pitch_deviation_db").get<double>(),
                  p.at("pitch_deviation_u_db").get<double>());
    out += line;
  }
  return out;
}

}  // namespace

std::vector<CommandSpec> SweepCommands() {
  const OptionSpec replicates{"replicates", "N", "replicates of every point, in [1, 100]"};
  const OptionSpec freqs{"freqs", "LIST",
                         "keep only the points at these frequencies [Hz], e.g. 0.5,1,2 (the X "
                         "frequency for dual points)"};
  const OptionSpec jobs{"jobs", "N", "worker threads (default: the number of cores); results are "
                                     "identical to a serial run"};
  std::vector<CommandSpec> commands;
  commands.push_back(
      {"sweep",
       "run a campaign on the digital twin: per point and axis the replicate means (and std) of "
       "sensitivity [dB], phase [deg], drift [%/s], amplitudes [deg]",
       {{"preset", "NAME", "paper-classical | paper-attitude | paper-dual | paper-turntable"},
        {"spec", "FILE", "campaign file (JSON of conelab.v1.CampaignSpec)"},
        replicates, freqs, DeviceOption(), SeedOption(), jobs, GeometryOption(), JsonOption()},
       Sweep, "", PointsTable});
  commands.push_back(
      {"compare",
       "the paper's comparison: classical cone and turntable swings at the same frequencies and "
       "amplitudes; deviation S_cone - S_turntable [dB] per axis",
       {freqs, DeviceOption(), replicates, SeedOption(), jobs, GeometryOption(), JsonOption()},
       Compare, "", CompareTable});
  return commands;
}

}  // namespace conelab::cli
