// `conelab identify`: the device's frequency response identified from a campaign's results (the
// JSON of `conelab sweep --json` or `conelab campaign results --json`): per axis a low-order model
// with a pure delay fitted to S(f) and phase(f), weighted by their uncertainties
// (core/analysis/frequency_response.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "clients/cpp/cli/commands.h"
#include "core/analysis/frequency_response.h"
#include "core/common/format.h"
#include "core/math/units.h"
#include "proto/convert/json_message.h"

namespace conelab::cli {
namespace {

double Field(const JsonValue& axis, const char* key, const std::string& where, bool required) {
  const JsonValue* v = Member(axis, key);
  if (v == nullptr && !required) return 0.0;
  if (v == nullptr || !v->is_number()) {
    throw UsageError("--input: " + where + " has no number \"" + key + "\"");
  }
  return v->get<double>();
}

// An uncertainty: absent is 0 (results stored before they were; the fit's floors apply), present
// it must be a number >= 0.
double UncertaintyField(const JsonValue& object, const char* key, const std::string& where) {
  const JsonValue* v = Member(object, key);
  if (v == nullptr) return 0.0;
  if (!v->is_number() || !(v->get<double>() >= 0.0)) {
    throw UsageError("--input: " + where + "." + key + " must be a number >= 0");
  }
  return v->get<double>();
}

// The axis's phase uncertainty without its time-skew term (a stamp offset common to every
// frequency is a delay, not a per-point error: it joins the delay's uncertainty once, after the
// fit), and that term as a time [s].
void PhaseUncertainty(const JsonValue& a, const std::string& where, double f_hz, double* u_rad,
                      double* skew_s) {
  const JsonValue* budget = Member(a, "uncertainty");
  if (budget != nullptr && !budget->is_object()) {
    throw UsageError("--input: " + where + ".uncertainty must be an object (the budgets)");
  }
  const JsonValue* phase = budget == nullptr ? nullptr : Member(*budget, "phase_deg");
  if (phase != nullptr && !phase->is_object()) {
    throw UsageError("--input: " + where + ".uncertainty.phase_deg must be an object (a budget)");
  }
  if (phase == nullptr) {
    *u_rad = DegToRad(UncertaintyField(a, "phase_u_deg", where));
    *skew_s = 0.0;
    return;
  }
  const std::string at = where + ".uncertainty.phase_deg";
  const double random = std::max(UncertaintyField(*phase, "type_a", at),
                                 UncertaintyField(*phase, "fit", at));
  const double pose = UncertaintyField(*phase, "pose", at);
  *u_rad = DegToRad(std::hypot(random, pose));
  *skew_s = UncertaintyField(*phase, "time_skew", at) / (360.0 * f_hz);
}

// Every axis object of every point, by axis name; *skew_s the largest stamp uncertainty [s].
std::vector<ResponsePoint> AxisPoints(const JsonValue& input, const char* axis, double* skew_s) {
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
    if (!(p.frequency_hz > 0.0)) {
      throw UsageError("--input: " + where + ".freq_hz must be > 0, got " +
                       FormatNumber(p.frequency_hz));
    }
    p.gain_u_db = UncertaintyField(*a, "sensitivity_u_db", where);
    double skew = 0.0;
    PhaseUncertainty(*a, where, p.frequency_hz, &p.phase_u_rad, &skew);
    *skew_s = std::max(*skew_s, skew);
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
  out["dc_gain_db"] = m.dc_gain_db;
  out["dc_gain_u_db"] = m.dc_gain_u_db;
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
  std::string text;
  if (path == "-") {
    text.assign(std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>());
  } else {
    std::error_code error;
    if (std::filesystem::is_directory(path, error)) {
      throw UsageError("--input: " + path + " is a directory, not a results file");
    }
    StatusOr<std::string> read = ReadTextFile(path);
    if (!read.ok()) throw UsageError("--input: " + read.status().message());
    text = std::move(*read);
  }
  JsonValue input;
  try {
    input = JsonValue::parse(text);
  } catch (const JsonValue::exception& e) {  // syntax, or a number beyond a double's range
    throw UsageError("--input: " + path + " is not JSON results: " + e.what());
  }
  JsonValue axes = JsonValue::object();
  for (const char* axis : {"roll", "pitch"}) {
    double skew_s = 0.0;
    const std::vector<ResponsePoint> points = AxisPoints(input, axis, &skew_s);
    if (points.empty()) continue;
    StatusOr<ResponseModel> model = IdentifyResponse(points, order);
    if (!model.ok()) throw UsageError("--input: " + std::string(axis) + ": " + model.status().message());
    model->delay_u_s = std::hypot(model->delay_u_s, skew_s);
    axes[axis] = ModelJson(*model, static_cast<int>(points.size()));
  }
  if (axes.empty()) throw UsageError("--input: " + path + " has no roll or pitch results");
  JsonValue out;
  out["axes"] = std::move(axes);
  return out;
}

std::string IdentifyTable(const JsonValue& result) {
  std::string out =
      "axis   order  bandwidth Hz (u)        damping (u)           delay ms (u)       DC gain dB (u)\n";
  char line[200];
  for (const auto& [axis, m] : result.at("axes").items()) {
    char damping[64] = "-";
    if (!m.at("damping").is_null()) {
      std::snprintf(damping, sizeof damping, "%.5f (%.2g)", m.at("damping").get<double>(),
                    m.at("damping_u").get<double>());
    }
    std::snprintf(line, sizeof line, "%-6s %5d  %9.5f (%-9.2g)  %-20s  %7.3f (%-7.2g)  %8.5f (%.2g)\n",
                  axis.c_str(), m.at("order").get<int>(), m.at("bandwidth_hz").get<double>(),
                  m.at("bandwidth_u_hz").get<double>(), damping,
                  1e3 * m.at("delay_s").get<double>(), 1e3 * m.at("delay_u_s").get<double>(),
                  m.at("dc_gain_db").get<double>(), m.at("dc_gain_u_db").get<double>());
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
           {{"input", "FILE", "the JSON of `conelab sweep --json` or `conelab campaign results --json` (- for stdin)"},
            {"order", "N", "1 or 2 (default: 2 when it explains the data significantly better)"},
            JsonOption()},
           Identify, "", IdentifyTable}};
}

}  // namespace conelab::cli
