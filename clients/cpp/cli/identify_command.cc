// `conelab identify`: the device's frequency response identified from a campaign's results (the
// JSON of `conelab sweep --json` or `conelab campaign results --json`): per axis a low-order model
// with a pure delay fitted to S(f) and phase(f), weighted by their uncertainties
// (core/analysis/frequency_response.h).
#include <cstdio>
#include <string>
#include <vector>

#include "clients/cpp/cli/commands.h"
#include "core/analysis/frequency_response.h"
#include "core/math/units.h"
#include "proto/convert/json_message.h"

namespace conelab::cli {
namespace {

double Field(const JsonValue& axis, const char* key, const std::string& where, bool required) {
  const JsonValue* v = Member(axis, key);
  if (v == nullptr || !v->is_number()) {
    if (!required) return 0.0;
    throw UsageError("--input: " + where + " has no number \"" + key + "\"");
  }
  return v->get<double>();
}

// Every axis object of every point, by axis name.
std::vector<ResponsePoint> AxisPoints(const JsonValue& input, const char* axis) {
  std::vector<ResponsePoint> out;
  const JsonValue* points = Member(input, "points");
  if (points == nullptr || !points->is_array()) {
    throw UsageError("--input: no \"points\" array (the JSON of `conelab sweep --json` or "
                     "`conelab campaign results --json`)");
  }
  for (size_t i = 0; i < points->size(); ++i) {
    const JsonValue* axes = Member((*points)[i], "axes");
    const JsonValue* a = axes == nullptr ? nullptr : Member(*axes, axis);
    if (a == nullptr) continue;
    const std::string where = "points[" + std::to_string(i) + "].axes." + axis;
    ResponsePoint p;
    p.frequency_hz = Field(*a, "freq_hz", where, true);
    p.gain_db = Field(*a, "sensitivity_db", where, true);
    p.phase_rad = DegToRad(Field(*a, "phase_deg", where, true));
    // Results stored before uncertainties were have none: the fit's floors apply.
    p.gain_u_db = Field(*a, "sensitivity_u_db", where, false);
    p.phase_u_rad = DegToRad(Field(*a, "phase_u_deg", where, false));
    out.push_back(p);
  }
  return out;
}

JsonValue ModelJson(const ResponseModel& m, int points) {
  JsonValue out;
  out["order"] = m.order;
  out["bandwidth_hz"] = m.bandwidth_hz;
  out["bandwidth_u_hz"] = m.bandwidth_u_hz;
  if (m.order == 2) {
    out["damping"] = m.damping;
    out["damping_u"] = m.damping_u;
  } else {
    out["damping"] = nullptr;  // a first-order model has none
    out["damping_u"] = nullptr;
  }
  out["natural_hz"] = m.natural_hz;
  out["natural_u_hz"] = m.natural_u_hz;
  out["delay_s"] = m.delay_s;
  out["delay_u_s"] = m.delay_u_s;
  out["points"] = points;
  out["chi2"] = m.chi2;
  out["dof"] = m.dof;
  out["birge_ratio"] = m.birge_ratio;
  return out;
}

JsonValue Identify(const ParsedArgs& args) {
  const std::string path = args.Required("input", "the JSON of `conelab sweep --json` or "
                                                  "`conelab campaign results --json`");
  const int order = args.Has("order")
                        ? static_cast<int>(args.WholeNumber("order", Range{1, 2}, "model order"))
                        : 0;
  StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) throw UsageError("--input: " + text.status().message());
  JsonValue input;
  try {
    input = JsonValue::parse(*text);
  } catch (const JsonValue::parse_error& e) {
    throw UsageError("--input: " + path + " is not JSON: " + e.what());
  }
  JsonValue axes = JsonValue::object();
  for (const char* axis : {"roll", "pitch"}) {
    const std::vector<ResponsePoint> points = AxisPoints(input, axis);
    if (points.empty()) continue;
    StatusOr<ResponseModel> model = IdentifyResponse(points, order);
    if (!model.ok()) throw UsageError("--input: " + std::string(axis) + ": " + model.status().message());
    axes[axis] = ModelJson(*model, static_cast<int>(points.size()));
  }
  if (axes.empty()) throw UsageError("--input: " + path + " has no roll or pitch results");
  JsonValue out;
  out["axes"] = std::move(axes);
  return out;
}

std::string IdentifyTable(const JsonValue& result) {
  std::string out = "axis   order  bandwidth Hz (u)      damping (u)       delay ms (u)\n";
  char line[160];
  for (const auto& [axis, m] : result.at("axes").items()) {
    const std::string damping =
        m.at("damping").is_null()
            ? std::string("-")
            : std::to_string(m.at("damping").get<double>()).substr(0, 6) + " (" +
                  std::to_string(m.at("damping_u").get<double>()).substr(0, 6) + ")";
    std::snprintf(line, sizeof line, "%-6s %5d  %8.4f (%.4f)   %-16s  %7.3f (%.3f)\n", axis.c_str(),
                  m.at("order").get<int>(), m.at("bandwidth_hz").get<double>(),
                  m.at("bandwidth_u_hz").get<double>(), damping.c_str(),
                  1e3 * m.at("delay_s").get<double>(), 1e3 * m.at("delay_u_s").get<double>());
    out += line;
  }
  return out;
}

}  // namespace

std::vector<CommandSpec> IdentifyCommands() {
  return {{"identify",
           "the device's frequency response from a campaign's results: per axis a first- or "
           "second-order model with a pure delay fitted to S(f) and phase(f), weighted by their "
           "uncertainties; -3 dB bandwidth, damping, delay, each with its standard uncertainty",
           {{"input", "FILE", "the JSON of `conelab sweep --json` or `conelab campaign results --json`"},
            {"order", "N", "1 or 2 (default: 2 when it explains the data significantly better)"},
            JsonOption()},
           Identify, "", IdentifyTable}};
}

}  // namespace conelab::cli
