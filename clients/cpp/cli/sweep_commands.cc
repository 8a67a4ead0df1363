#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "clients/cpp/cli/commands.h"
#include "core/math/units.h"
#include "proto/convert/campaign_convert.h"
#include "proto/convert/json_message.h"

namespace conelab::cli {
namespace {

// A progress bar on stderr, only when stderr is a terminal.
class ProgressBar {
 public:
  explicit ProgressBar(std::string label) : label_(std::move(label)), tty_(isatty(2) == 1) {}
  ~ProgressBar() {
    if (tty_ && drawn_) std::fputs("\n", stderr);
  }
  void Update(int done, int total) {
    if (!tty_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    const int width = 40;
    const int filled = total > 0 ? width * done / total : width;
    std::fprintf(stderr, "\r%s [%.*s%*s] %d/%d runs", label_.c_str(), filled,
                 "########################################", width - filled, "", done, total);
    std::fflush(stderr);
    drawn_ = true;
  }

 private:
  std::string label_;
  bool tty_;
  bool drawn_ = false;
  std::mutex mutex_;
};

int ParseJobs(const ParsedArgs& args) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (!args.Has("jobs")) return hardware;
  const double jobs = args.Number("jobs", Range{1, 256, false, false, ""}, "worker threads");
  if (jobs != std::floor(jobs)) throw UsageError("--jobs must be a whole number");
  return static_cast<int>(jobs);
}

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
  if (args.Has("replicates")) {
    const double r = args.Number("replicates", Range{1, kMaxReplicates, false, false, ""},
                                 "replicates of every point");
    if (r != std::floor(r)) throw UsageError("--replicates must be a whole number");
    spec->set_replicates(static_cast<int>(r));
  }
  if (args.Has("freqs")) {
    const Status filtered = FilterCampaignFrequencies(ParseFrequencyList(*args.Optional("freqs")), spec);
    if (!filtered.ok()) throw UsageError("--" + filtered.message());
  }
  if (args.Has("device")) {
    spec->set_device(ParseDevice(args, "").name);
    for (v1::TestPoint& p : *spec->mutable_points()) p.clear_device();
  }
  if (args.Has("seed")) spec->set_seed(ParseSeed(args));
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

JsonValue Stats(const rig::AxisStatistics& s) {
  JsonValue out;
  out.Set("freq_hz", s.mean.frequency_hz);
  out.Set("platform_amplitude_deg", RadToDeg(s.mean.platform_amplitude_rad));
  out.Set("sensor_amplitude_deg", RadToDeg(s.mean.sensor_amplitude_rad));
  out.Set("sensitivity_db", s.mean.sensitivity_db);
  out.Set("phase_deg", RadToDeg(s.mean.phase_rad));
  out.Set("relative_drift_pct_s", s.mean.relative_drift_pct_s);
  out.Set("residual_rms_deg", RadToDeg(s.mean.residual_rms_rad));
  out.Set("sensitivity_db_std", s.std.sensitivity_db);
  out.Set("platform_amplitude_deg_std", RadToDeg(s.std.platform_amplitude_rad));
  out.Set("sensor_amplitude_deg_std", RadToDeg(s.std.sensor_amplitude_rad));
  out.Set("phase_deg_std", RadToDeg(s.std.phase_rad));
  out.Set("relative_drift_pct_s_std", s.std.relative_drift_pct_s);
  out.Set("tracking_gain", s.mean.tracking_gain);
  out.Set("replicates", s.replicates);
  return out;
}

}  // namespace

// Runs a campaign and returns its "points" array in the sweep JSON shape.
JsonValue::Array RunCampaignPoints(const v1::CampaignSpec& spec, const StewartGeometry& geometry,
                                   int jobs, const std::string& label,
                                   const std::string& source_text = "",
                                   const std::string& source_path = "") {
  StatusOr<rig::Campaign> campaign = PlanCampaign(spec, geometry);
  if (!campaign.ok()) {
    if (source_path.empty()) throw UsageError(campaign.status().message());
    throw UsageError("--spec: " +
                     LocateFieldError(campaign.status(), source_text, source_path).message());
  }
  ProgressBar bar(label);
  const StatusOr<rig::CampaignResult> result = rig::RunCampaign(
      *campaign, jobs, [&](const rig::CampaignProgress& p) { bar.Update(p.runs_done, p.runs_total); });
  if (!result.ok()) throw std::runtime_error(result.status().ToString());
  JsonValue::Array points;
  for (size_t i = 0; i < campaign->points.size(); ++i) {
    const MotionSpec& motion = campaign->points[i].point.motion;
    JsonValue p;
    p.Set("motion", MotionName(motion));
    double fx = FastestFrequency(motion), fy = fx;
    if (const auto* d = std::get_if<DualFrequencyCone>(&motion)) {
      fx = d->frequency_x_hz;
      fy = d->frequency_y_hz;
    }
    p.Set("freq_hz", fx);
    p.Set("freq_x_hz", fx);
    p.Set("freq_y_hz", fy);
    p.Set("cone_angle_deg", RadToDeg(MotionAmplitude(motion)));
    if (const auto* a = std::get_if<AttitudeCone>(&motion)) {
      const double d[3] = {RadToDeg(a->deflection.roll_rad), RadToDeg(a->deflection.pitch_rad),
                           RadToDeg(a->deflection.yaw_rad)};
      p.Set("deflection_deg", NumberArray(d, 3));
    }
    if (const auto* t = std::get_if<TurntableSwing>(&motion)) {
      p.Set("axis", t->axis == SwingAxis::kRoll ? "roll" : "pitch");
    }
    std::vector<rig::AxisResult> roll, pitch;
    for (const rig::PointResult& r : result->results[i]) {
      if (r.roll) roll.push_back(*r.roll);
      if (r.pitch) pitch.push_back(*r.pitch);
    }
    JsonValue axes = JsonValue::EmptyObject();
    if (!roll.empty()) axes.Set("roll", Stats(rig::Summarize(roll)));
    if (!pitch.empty()) axes.Set("pitch", Stats(rig::Summarize(pitch)));
    p.Set("axes", std::move(axes));
    points.push_back(std::move(p));
  }
  return points;
}

namespace {

JsonValue Sweep(const ParsedArgs& args) {
  const StewartGeometry geometry = LoadGeometry(args);
  std::string text, path;
  const v1::CampaignSpec spec = CampaignFromArgs(args, &text, &path);
  JsonValue out;
  out.Set("points", RunCampaignPoints(spec, geometry, ParseJobs(args), "sweep", text, path));
  return out;
}

std::string Cell(const JsonValue* axis, const char* key, const char* format) {
  if (axis == nullptr || axis->Get(key) == nullptr) return "";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, format, axis->Get(key)->Number());
  return buffer;
}

std::string SweepTable(const JsonValue& result) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %6s %6s %7s | %9s %7s %8s %9s | %9s %7s %8s %9s\n",
                "motion", "fx Hz", "fy Hz", "cone°", "roll S dB", "std", "phase°", "drift%/s",
                "pitch S", "std", "phase°", "drift%/s");
  out += line;
  for (const JsonValue& p : *result.Get("points")->array()) {
    const JsonValue* axes = p.Get("axes");
    const JsonValue* roll = axes->Get("roll");
    const JsonValue* pitch = axes->Get("pitch");
    std::snprintf(line, sizeof line, "%-10s %6.2f %6.2f %7.3f | %9s %7s %8s %9s | %9s %7s %8s %9s\n",
                  p.Get("motion")->String()->c_str(), p.Get("freq_x_hz")->Number(),
                  p.Get("freq_y_hz")->Number(), p.Get("cone_angle_deg")->Number(),
                  Cell(roll, "sensitivity_db", "%.4f").c_str(),
                  Cell(roll, "sensitivity_db_std", "%.4f").c_str(),
                  Cell(roll, "phase_deg", "%.2f").c_str(),
                  Cell(roll, "relative_drift_pct_s", "%.4f").c_str(),
                  Cell(pitch, "sensitivity_db", "%.4f").c_str(),
                  Cell(pitch, "sensitivity_db_std", "%.4f").c_str(),
                  Cell(pitch, "phase_deg", "%.2f").c_str(),
                  Cell(pitch, "relative_drift_pct_s", "%.4f").c_str());
    out += line;
  }
  return out;
}

double AxisSensitivity(const JsonValue& point, const char* axis) {
  const JsonValue* a = point.Get("axes")->Get(axis);
  return a == nullptr ? std::nan("") : a->Get("sensitivity_db")->Number();
}

JsonValue Compare(const ParsedArgs& args) {
  const StewartGeometry geometry = LoadGeometry(args);
  v1::CampaignSpec cone = *PresetCampaign("paper-classical");
  v1::CampaignSpec table = *PresetCampaign("paper-turntable");
  ApplyOverrides(args, &cone);
  ApplyOverrides(args, &table);
  const int jobs = ParseJobs(args);
  const JsonValue::Array cone_points = RunCampaignPoints(cone, geometry, jobs, "cone");
  const JsonValue::Array table_points = RunCampaignPoints(table, geometry, jobs, "turntable");
  JsonValue::Array points;
  for (const JsonValue& c : cone_points) {
    const double f = c.Get("freq_hz")->Number();
    double table_roll = std::nan(""), table_pitch = std::nan("");
    for (const JsonValue& t : table_points) {
      if (std::fabs(t.Get("freq_hz")->Number() - f) > 1e-9) continue;
      if (*t.Get("axis")->String() == "roll") table_roll = AxisSensitivity(t, "roll");
      if (*t.Get("axis")->String() == "pitch") table_pitch = AxisSensitivity(t, "pitch");
    }
    const double cone_roll = AxisSensitivity(c, "roll"), cone_pitch = AxisSensitivity(c, "pitch");
    JsonValue p;
    p.Set("freq_hz", f);
    p.Set("roll_deviation_db", cone_roll - table_roll);
    p.Set("pitch_deviation_db", cone_pitch - table_pitch);
    p.Set("cone_angle_deg", c.Get("cone_angle_deg")->Number());
    p.Set("cone_roll_sensitivity_db", cone_roll);
    p.Set("cone_pitch_sensitivity_db", cone_pitch);
    p.Set("table_roll_sensitivity_db", table_roll);
    p.Set("table_pitch_sensitivity_db", table_pitch);
    points.push_back(std::move(p));
  }
  JsonValue out;
  out.Set("points", std::move(points));
  return out;
}

std::string CompareTable(const JsonValue& result) {
  std::string out = "  f Hz   roll dev dB  pitch dev dB   (S cone - S turntable)\n";
  char line[128];
  for (const JsonValue& p : *result.Get("points")->array()) {
    std::snprintf(line, sizeof line, "%6.2f  %11.4f  %12.4f\n", p.Get("freq_hz")->Number(),
                  p.Get("roll_deviation_db")->Number(), p.Get("pitch_deviation_db")->Number());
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
       Sweep, SweepTable});
  commands.push_back(
      {"compare",
       "the paper's comparison: classical cone and turntable swings at the same frequencies and "
       "amplitudes; deviation S_cone - S_turntable [dB] per axis",
       {freqs, DeviceOption(), replicates, SeedOption(), jobs, GeometryOption(), JsonOption()},
       Compare, CompareTable});
  return commands;
}

}  // namespace conelab::cli
