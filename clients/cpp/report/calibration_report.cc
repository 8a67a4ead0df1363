#include "clients/cpp/report/calibration_report.h"

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include "core/common/format.h"
#include "clients/cpp/report/svg_plot.h"
#include "core/analysis/statistics.h"
#include "core/common/fnv.h"

#ifndef CONELAB_VERSION
#define CONELAB_VERSION "0.0.0"
#endif

namespace conelab::report {
namespace {

constexpr const char* kIdMark = "@@REPORT-ID@@";
constexpr const char* kIssuedMark = "@@ISSUED@@";
constexpr const char* kPalette[] = {"#1f5fa8", "#c0392b", "#2e8b57", "#8e44ad", "#d35400", "#16a085", "#7f8c8d", "#b7950b"};

std::string H(const std::string& text) { return EscapeXml(text); }

std::string Fixed(double v, int decimals) { return std::isfinite(v) ? FormatFixed(v, decimals) : "—"; }

std::string Number(double v) {
  if (!std::isfinite(v)) return "—";
  char text[64];
  std::snprintf(text, sizeof text, "%.10g", v);
  return text;
}

// A value and its expanded uncertainty, both to the decimal place of U's second significant
// digit (JCGM 100 §7.2.6); "value ± U".
std::string WithU(double value, double expanded) {
  if (!std::isfinite(value)) return "—";
  if (!(expanded > 0.0) || !std::isfinite(expanded)) return Fixed(value, 4) + " ± —";
  int decimals = 1 - static_cast<int>(std::floor(std::log10(expanded)));
  // 0.0996 rounds to 0.100 at three decimals: two significant digits are 0.10.
  if (std::round(expanded * std::pow(10.0, decimals)) >= 100.0) decimals -= 1;
  decimals = std::max(0, decimals);
  return Fixed(value, decimals) + " ± " + Fixed(expanded, decimals);
}

std::string Row(const std::vector<std::string>& cells, const char* tag = "td") {
  std::string row = "<tr>";
  for (const std::string& c : cells) row += std::string("<") + tag + ">" + c + "</" + tag + ">";
  return row + "</tr>\n";
}

std::string Table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                  const std::string& cls = "") {
  std::string t = "<table" + (cls.empty() ? std::string() : " class=\"" + cls + "\"") + ">\n";
  std::vector<std::string> escaped;
  for (const std::string& h : head) escaped.push_back(H(h));
  t += Row(escaped, "th");
  for (const auto& r : rows) t += Row(r);
  return t + "</table>\n";
}

std::string Field(const std::string& name, const std::string& value_html) {
  return "<tr><th>" + H(name) + "</th><td>" + value_html + "</td></tr>\n";
}

std::string OrNotStated(const std::string& text, const std::string& how) {
  return text.empty() ? "<span class=\"missing\">not stated" + (how.empty() ? "" : " (" + H(how) + ")") + "</span>"
                      : H(text);
}

std::string DateOr(double unix_s) { return unix_s > 0.0 ? IsoUtc(unix_s) : "—"; }

const v1::AxisStatistics* StatsOf(const v1::PointResult& p, const std::string& axis) {
  for (const v1::AxisStatistics& s : p.stats()) {
    if (s.axis() == axis) return &s;
  }
  return nullptr;
}

double AxisFrequency(const v1::PointResult& p) { return p.motion() == "dual" ? p.freq_x_hz() : p.freq_hz(); }

// The curve a point belongs to on a plot against frequency: one per motion and what else
// changes it (a dual cone's Y frequency, an attitude cone's deflection, the direction).
std::string FamilyOf(const v1::PointResult& p) {
  std::string family;
  if (p.motion() == "dual") {
    family = "dual, f_y = " + Number(p.freq_y_hz()) + " Hz";
  } else if (p.motion() == "attitude") {
    family = "attitude, deflection " + Number(p.deflection().phi_deg()) + "/" + Number(p.deflection().theta_deg()) +
             "/" + Number(p.deflection().psi_deg()) + " deg";
  } else if (p.motion() == "turntable") {
    family = "turntable swing";
  } else {
    family = "classical cone";
  }
  if (p.reversed()) family += ", reversed";
  return family;
}

// The device profile point `index` ran: its own, else the campaign's, else the default.
std::string DeviceOf(const v1::CampaignSpec& spec, int index) {
  if (index >= 0 && index < spec.points_size() && !spec.points(index).device().empty()) {
    return spec.points(index).device();
  }
  return spec.device().empty() ? "bw-vg500" : spec.device();
}

// Every profile the campaign's points ran, in order of first use.
std::string DevicesOf(const ReportInput& in) {
  std::vector<std::string> devices;
  for (int i = 0; i < std::max(1, in.spec.points_size()); ++i) {
    const std::string d = DeviceOf(in.spec, i);
    if (std::find(devices.begin(), devices.end(), d) == devices.end()) devices.push_back(d);
  }
  std::string out;
  for (const std::string& d : devices) out += (out.empty() ? "" : ", ") + d;
  return out;
}

struct Quantity {
  const char* title;
  const char* unit;
  double (v1::AxisStatistics::*value)() const;
  const v1::Uncertainty& (v1::UncertaintyBudget::*budget)() const;
};

const Quantity kQuantities[] = {
    {"tilt sensitivity S", "dB", &v1::AxisStatistics::sensitivity_db, &v1::UncertaintyBudget::sensitivity_db},
    {"phase", "deg", &v1::AxisStatistics::phase_deg, &v1::UncertaintyBudget::phase_deg},
    {"relative drift V_p", "%/s", &v1::AxisStatistics::relative_drift_pct_s,
     &v1::UncertaintyBudget::relative_drift_pct_s},
};

std::string Plots(const ReportInput& in) {
  // With more than one item, a curve is one item's: its serial is in the legend.
  std::vector<std::string> serials;
  for (const std::string& serial : in.point_serials) {
    if (!serial.empty() && std::find(serials.begin(), serials.end(), serial) == serials.end()) serials.push_back(serial);
  }
  const auto curve_of = [&](const v1::PointResult& p) {
    const size_t i = static_cast<size_t>(p.point_index());
    return FamilyOf(p) + (serials.size() > 1 && i < in.point_serials.size() ? ", " + in.point_serials[i] : "");
  };
  std::vector<std::string> families;
  for (const v1::PointResult& p : in.points) {
    const std::string f = curve_of(p);
    if (std::find(families.begin(), families.end(), f) == families.end()) families.push_back(f);
  }
  const bool dual = std::any_of(in.points.begin(), in.points.end(),
                                [](const v1::PointResult& p) { return p.motion() == "dual"; });
  std::string out = "<div class=\"plots\">\n";
  for (const Quantity& q : kQuantities) {
    for (const char* axis : {"roll", "pitch"}) {
      PlotSpec spec;
      spec.title = std::string(q.title) + ", " + axis;
      spec.x_label = dual ? "frequency [Hz] (dual cones: f_x)" : "frequency [Hz]";
      spec.y_label = std::string(q.title) + " [" + q.unit + "]";
      // Two plots across an A4 page: drawn at about the size they print, so their text reads.
      spec.width_px = 460;
      spec.height_px = 270;
      for (size_t k = 0; k < families.size(); ++k) {
        PlotSeries s;
        s.label = families[k];
        s.color = kPalette[k % (sizeof kPalette / sizeof kPalette[0])];
        for (const v1::PointResult& p : in.points) {
          const v1::AxisStatistics* st = StatsOf(p, axis);
          if (st == nullptr || curve_of(p) != families[k]) continue;
          s.x.push_back(AxisFrequency(p));
          s.y.push_back(((*st).*(q.value))());
          s.u.push_back(((st->uncertainty()).*(q.budget))().expanded());
        }
        if (!s.x.empty()) spec.series.push_back(std::move(s));
      }
      out += "<figure>" + RenderSvg(spec) + "</figure>\n";
    }
  }
  return out + "</div>\n<p class=\"note\">Markers: replicate means; bars and bands: expanded uncertainty U "
               "(about 95 %).</p>\n";
}

std::string MethodSection(const ReportInput& in) {
  std::vector<std::vector<std::string>> rows;
  for (const v1::PointResult& p : in.points) {
    std::string what = p.motion();
    if (p.motion() == "attitude") {
      what += " (φ " + Number(p.deflection().phi_deg()) + ", θ " + Number(p.deflection().theta_deg()) + ", ψ " +
              Number(p.deflection().psi_deg()) + " deg)";
    }
    if (p.motion() == "turntable") what += " (" + p.swing_axis() + ")";
    if (p.reversed()) what += ", reversed";
    const std::string freq = p.motion() == "dual" ? Number(p.freq_x_hz()) + " / " + Number(p.freq_y_hz())
                                                  : Number(p.freq_hz());
    int n = 0;
    for (const v1::AxisStatistics& s : p.stats()) n = std::max(n, s.replicates());
    const size_t i = static_cast<size_t>(p.point_index());
    const uint64_t seed = i < in.point_seeds.size() ? in.point_seeds[i] : 0;
    const std::string serial = i < in.point_serials.size() && !in.point_serials[i].empty()
                                   ? in.point_serials[i]
                                   : in.rigs.size() == 1 ? in.rigs[0].device_serial : "";
    rows.push_back({std::to_string(p.point_index()), H(what), freq, Fixed(p.cone_angle_deg(), 4),
                    Fixed(p.settle_s(), 3), Fixed(p.window_s(), 3), std::to_string(n),
                    H(DeviceOf(in.spec, p.point_index())), serial.empty() ? "—" : H(serial),
                    seed != 0 ? std::to_string(seed) : "—"});
  }
  std::string out = "<h2>5. Method</h2>\n";
  out += "<p>Dynamic tilt test with conical motions on a six-degree-of-freedom Stewart platform "
         "(conelab, the method of docs/analysis.md). The device under test rides the platform while "
         "it draws each motion below; the reference is the platform's <em>actual</em> tilt, from the "
         "forward kinematics of its measured leg lengths (turntable swings: the turntable's measured "
         "axis angle). After a settling time the platform's and the "
         "device's roll and pitch are fitted over the analysis window with every sinusoid the motion "
         "contains and a linear drift. Tilt sensitivity S = 20·lg(A<sub>device</sub>/A<sub>platform</sub>) "
         "[dB]; phase: the device relative to the platform (negative: the device lags) [deg]; relative "
         "drift V<sub>p</sub> = (V<sub>device</sub> − V<sub>platform</sub>)/A<sub>platform</sub> [%/s]. "
         "Each point runs its replicates with their own seeds; the figures are replicate means.</p>\n";
  out += "<table class=\"fields\">\n";
  out += Field("campaign", H(in.campaign_name) + " (" + H(in.campaign_id) + ")");
  out += Field("device profile", H(DevicesOf(in)));
  out += Field("replicates per point", std::to_string(in.spec.replicates() > 0 ? in.spec.replicates() : 1));
  out += Field("pacing", in.pacing.empty() ? "the rig's default" : H(in.pacing) +
                                                 (in.pacing == "fast" ? " (simulation faster than real time)" : ""));
  out += Field("campaign seed", in.spec.seed() != 0 ? std::to_string(in.spec.seed()) : "1 (default)");
  out += Field("sensor offset from the apex [m]", Number(in.spec.sensor_offset_m().x_m()) + ", " +
                                                    Number(in.spec.sensor_offset_m().y_m()) + ", " +
                                                    Number(in.spec.sensor_offset_m().z_m()));
  out += "</table>\n";
  out += Table({"point", "motion", "f [Hz] (dual: x / y)", "cone angle [deg]", "settle [s]", "window [s]",
                "replicates", "device", "serial", "seed"},
               rows, "method");
  return out;
}

std::string ResultsSection(const ReportInput& in) {
  std::vector<std::vector<std::string>> rows;
  for (const v1::PointResult& p : in.points) {
    for (const v1::AxisStatistics& s : p.stats()) {
      if (!std::isfinite(s.sensitivity_db())) continue;
      const v1::UncertaintyBudget& b = s.uncertainty();
      // Each U with its own coverage factor: the quantities' degrees of freedom differ.
      const auto cell = [](double value, const v1::Uncertainty& u) {
        return WithU(value, u.expanded()) + " <span class=\"k\">k " + Fixed(u.coverage_factor(), 2) + "</span>";
      };
      rows.push_back({std::to_string(p.point_index()), H(FamilyOf(p)), Number(s.freq_hz()), H(s.axis()),
                      std::to_string(s.replicates()), cell(s.sensitivity_db(), b.sensitivity_db()),
                      cell(s.phase_deg(), b.phase_deg()), cell(s.relative_drift_pct_s(), b.relative_drift_pct_s()),
                      cell(s.tilt_offset_deg(), b.tilt_offset_deg()), Fixed(s.platform_amplitude_deg(), 4)});
    }
  }
  std::string out = "<h2>8. Results</h2>\n<p class=\"note\">Per point and axis, the replicate means: f the axis's "
                    "fitted frequency, n the replicates, each figure ± its expanded uncertainty U with its coverage "
                    "factor k, the offset the device's steady-state tilt offset, A platform the tilt amplitude the "
                    "platform achieved (the reference's).</p>\n";
  if (rows.empty()) out += "<p class=\"missing\">No point has all its replicates: there are no results to report.</p>\n";
  out += Table({"pt", "motion", "f [Hz]", "axis", "n", "S [dB] ± U (k)", "phase [deg] ± U (k)",
                "V_p [%/s] ± U (k)", "offset [deg] ± U (k)", "A platform [deg]"},
               rows, "results");
  out += Plots(in);

  // Cone against turntable at the same frequency and axis (the paper's Table 3).
  std::vector<std::vector<std::string>> deviations;
  std::string across_items;
  const auto serial_of = [&](const v1::PointResult& p) {
    const size_t i = static_cast<size_t>(p.point_index());
    return i < in.point_serials.size() ? in.point_serials[i] : std::string();
  };
  for (const v1::PointResult& cone : in.points) {
    if (cone.motion() != "classical" || cone.reversed()) continue;
    for (const v1::PointResult& table : in.points) {
      if (table.motion() != "turntable" || std::fabs(table.freq_hz() - cone.freq_hz()) > 1e-9 * cone.freq_hz()) continue;
      // A comparison of the two methods needs one item under both: two inclinometers' difference
      // is not the method's.
      if (serial_of(cone) != serial_of(table)) {
        across_items = serial_of(cone) + " (cone) and " + serial_of(table) + " (turntable)";
        continue;
      }
      const v1::AxisStatistics* a = StatsOf(cone, table.swing_axis());
      const v1::AxisStatistics* b = StatsOf(table, table.swing_axis());
      if (a == nullptr || b == nullptr) continue;
      const v1::Uncertainty& ua = a->uncertainty().sensitivity_db();
      const v1::Uncertainty& ub = b->uncertainty().sensitivity_db();
      const double u = std::hypot(ua.combined(), ub.combined());
      // Welch–Satterthwaite for the difference (a zero dof counts as infinite).
      const auto term = [](const v1::Uncertainty& x) {
        return x.dof() > 0.0 ? std::pow(x.combined(), 4) / x.dof() : 0.0;
      };
      const double denominator = term(ua) + term(ub);
      const double dof = denominator > 0.0 ? std::pow(u, 4) / denominator : std::numeric_limits<double>::infinity();
      const double k = CoverageFactor95(dof);
      deviations.push_back({Number(cone.freq_hz()), H(table.swing_axis()),
                            WithU(a->sensitivity_db(), ua.expanded()), WithU(b->sensitivity_db(), ub.expanded()),
                            WithU(a->sensitivity_db() - b->sensitivity_db(), k * u), Fixed(k, 2)});
    }
  }
  if (!across_items.empty()) {
    out += "<p class=\"note\">Cone against turntable swing: not compared, the cones and the swings ran with different "
           "items (" + H(across_items) + ").</p>\n";
  }
  if (!deviations.empty()) {
    out += "<h3>Cone against turntable swing (same frequency, the swing's axis)</h3>\n";
    out += Table({"f [Hz]", "axis", "S cone [dB] ± U", "S turntable [dB] ± U", "S cone − S turntable [dB] ± U", "k"},
                 deviations);
  }
  return out;
}

std::string Css() {
  return R"(<style>
@page { size: A4; margin: 18mm 14mm 16mm 14mm;
  @top-left { content: "conelab calibration report"; font: 8pt sans-serif; color: #555; }
  @top-right { content: "@@REPORT-ID@@ · page " counter(page) " of " counter(pages); font: 8pt sans-serif; color: #555; }
  @bottom-left { content: "Issued @@ISSUED@@"; font: 8pt sans-serif; color: #555; } }
body { font: 10pt/1.35 sans-serif; color: #111; max-width: 190mm; margin: 0 auto; }
h1 { font-size: 16pt; margin: 0 0 2mm; } h2 { font-size: 12pt; margin: 5mm 0 1.5mm; border-bottom: 1px solid #999; }
h3 { font-size: 10.5pt; margin: 3mm 0 1mm; } h2, h3 { break-after: avoid; } table.sign, .end { break-inside: avoid; }
table { border-collapse: collapse; margin: 1mm 0 3mm; font-size: 8.5pt; }
th, td { border: 1px solid #bbb; padding: 0.6mm 1.6mm; text-align: left; vertical-align: top; }
th { background: #f1f3f6; font-weight: 600; }
table.fields th { width: 52mm; }
table.results, table.method { font-size: 7pt; } table.results td, table.results th { padding: 0.3mm 0.8mm; } table.method td { white-space: nowrap; } table.results td { font-variant-numeric: tabular-nums; white-space: nowrap; padding: 0.4mm 1.2mm; }
.plots { display: grid; grid-template-columns: 1fr 1fr; gap: 2mm; }
figure { margin: 0; break-inside: avoid; } figure svg { width: 100%; height: auto; }
.missing { color: #a40; } .warning { border: 2px solid #a40; padding: 2mm; color: #a40; font-weight: bold; }
.note { font-size: 8.5pt; color: #444; } .id { font-family: monospace; } .k { color: #555; font-size: 6.5pt; }
.sign { margin-top: 6mm; } .end { text-align: center; margin-top: 6mm; font-weight: bold; }
@media screen { body { padding: 8mm; } }
</style>
)";
}

}  // namespace

std::string IsoUtc(double unix_s) {
  const std::time_t t = static_cast<std::time_t>(std::floor(unix_s));
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

StatusOr<int64_t> ParseIsoUtc(const std::string& given) {
  // Also the forms the CLI prints ("2026-12-23 15:31:03", UTC) and a date alone (its midnight).
  std::string text = given;
  if (text.size() == 10) text += "T00:00:00Z";
  if (text.size() == 19 && text[10] == ' ') text = text.substr(0, 10) + "T" + text.substr(11) + "Z";
  std::tm tm{};
  int consumed = 0;
  if (text.size() != 20 ||
      std::sscanf(text.c_str(), "%4d-%2d-%2dT%2d:%2d:%2dZ%n", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour,
                  &tm.tm_min, &tm.tm_sec, &consumed) != 6 ||
      consumed != 20 || tm.tm_year < 1970 || tm.tm_year > 9999 || tm.tm_mon < 1 || tm.tm_mon > 12 ||
      tm.tm_mday < 1 || tm.tm_mday > 31 || tm.tm_hour > 23 || tm.tm_min > 59 || tm.tm_sec > 59) {
    return InvalidArgument("a UTC time YYYY-MM-DDTHH:MM:SSZ, YYYY-MM-DD HH:MM:SS or YYYY-MM-DD "
                           "(e.g. 2026-12-23T10:00:00Z), got '" + given + "'");
  }
  const int year = tm.tm_year, month = tm.tm_mon, day = tm.tm_mday;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  const int64_t t = static_cast<int64_t>(timegm(&tm));
  // timegm normalises 2026-02-31 into March: such a date does not exist.
  std::tm back{};
  const std::time_t tt = static_cast<std::time_t>(t);
  gmtime_r(&tt, &back);
  if (back.tm_year + 1900 != year || back.tm_mon + 1 != month || back.tm_mday != day) {
    return InvalidArgument("no such date: '" + given + "'");
  }
  return t;
}

// Points whose drift protocol is shorter than the method's (docs/analysis.md): a settle of five
// filter time constants and a window covering 10 s. Their drifts and offsets still carry the
// filter's transient.
std::string ProtocolDeviations(const ReportInput& in) {
  std::string points;
  for (const v1::PointResult& p : in.points) {
    const double settle_min = std::max(1.0, 5.0 * p.filter_time_constant_s());
    const bool short_settle = p.filter_time_constant_s() > 0.0 && p.settle_s() + 1e-6 < settle_min;
    const bool short_window = p.window_s() > 0.0 && p.window_s() + 1e-6 < 10.0;
    if (!short_settle && !short_window) continue;
    points += (points.empty() ? "" : "; ") + std::string("point ") + std::to_string(p.point_index()) + " (settle " +
              Fixed(p.settle_s(), 1) + " s" + (short_settle ? " < " + Fixed(settle_min, 1) + " s" : "") + ", window " +
              Fixed(p.window_s(), 1) + " s" + (short_window ? " < 10 s" : "") + ")";
  }
  return points;
}

Report RenderReport(const ReportInput& in) {
  const bool complete = in.state == "finished";
  const bool draft = in.authorized_by.empty();
  bool simulated = in.rigs.empty();
  for (const RigDescription& r : in.rigs) simulated = simulated || r.backend == "twin";
  // The items (serials) the results are of: one per rig, or each point's own.
  std::vector<std::string> serials;
  const auto add_serial = [&](const std::string& serial) {
    if (!serial.empty() && std::find(serials.begin(), serials.end(), serial) == serials.end()) serials.push_back(serial);
  };
  for (const std::string& serial : in.point_serials) add_serial(serial);
  if (serials.empty()) {
    for (const RigDescription& r : in.rigs) add_serial(r.device_serial);
  }
  std::string serial_text;
  for (const std::string& serial : serials) serial_text += (serial_text.empty() ? "" : ", ") + serial;
  const std::string deviations = ProtocolDeviations(in);

  std::string css = Css();
  if (draft) {
    // A draft says so on every page, not only in its last section.
    css.replace(css.find("@page { size: A4;"), std::string("@page { size: A4;").size(),
                "@page { size: A4;\n  @bottom-right { content: \"DRAFT: not authorised\"; font: bold 9pt sans-serif; color: #a40; }");
  }
  std::string h = "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Calibration report " +
                  std::string(kIdMark) + "</title>\n" + css + "</head>\n<body>\n";
  h += "<h1>Calibration report</h1>\n<p>Report <span class=\"id\">" + std::string(kIdMark) + "</span>, issued " +
       kIssuedMark + ". Tilt sensitivity, phase and relative drift of an inclinometer under conical motion.</p>\n";
  if (draft) h += "<p class=\"warning\">Draft: not authorised. Nobody has signed this report.</p>\n";
  if (!complete) {
    h += "<p class=\"warning\">Incomplete: the campaign is " + H(in.state) + " (" + H(in.progress) + ")" +
         (in.message.empty() ? std::string() : ": " + H(in.message)) +
         ". Points without all their replicates are not reported.</p>\n";
  }
  if (serials.size() > 1) {
    h += "<p class=\"warning\">More than one item: the points ran with different inclinometers mounted (" +
         H(serial_text) + "); each result is of the item of its point (section 5).</p>\n";
  }
  if (simulated) {
    h += "<p class=\"warning\">Simulation: these results come from conelab's digital twin of the rig and the "
         "device, not from a physical instrument. They are not a calibration and are not traceable to the SI.</p>\n";
  }

  h += "<h2>1. Laboratory</h2>\n<table class=\"fields\">\n";
  h += Field("laboratory", OrNotStated(in.lab_name, ""));
  h += Field("address", OrNotStated(in.lab_address, ""));
  std::string rig_ids;
  for (const RigDescription& r : in.rigs) rig_ids += (rig_ids.empty() ? "" : ", ") + r.rig_id;
  h += Field("location of the measurements",
             rig_ids.empty() ? "—" : std::string(in.rigs.size() == 1 ? "the rig " : "the rigs ") + H(rig_ids) +
                                         " of the laboratory");
  h += Field("data source", H(in.server));
  h += Field("campaign submitted by (account)", OrNotStated(in.submitter, ""));
  for (const RigDescription& r : in.rigs) {
    std::string stages = r.has_hexapod ? "Stewart platform" : "";
    if (r.has_turntable) stages += std::string(stages.empty() ? "" : " and ") + "two-axis turntable";
    h += Field("rig " + r.rig_id, H(r.backend == "twin" ? "digital twin (simulation)" : r.backend) +
                                      (stages.empty() ? "" : ", " + stages) + ", servo rate " + Number(r.servo_rate_hz) +
                                      " Hz" +
                                      (r.has_hexapod ? ", platform geometry <span class=\"id\">" + H(r.geometry_digest) +
                                                           "</span>"
                                                     : ""));
  }
  h += "</table>\n<h2>2. Customer</h2>\n<table class=\"fields\">\n";
  h += Field("customer (name, contact)", OrNotStated(in.customer, ""));
  h += "</table>\n<h2>3. Item calibrated</h2>\n<table class=\"fields\">\n";
  h += Field("item", "MEMS inclinometer (tri-axis accelerometer, gyroscope, fusion filter), profile " +
                         H(DevicesOf(in)) + (DevicesOf(in).find(',') != std::string::npos ? " (per point: section 5)" : ""));
  h += Field(serials.size() > 1 ? "serial numbers (per point: section 5)" : "serial number", OrNotStated(serial_text, ""));
  h += Field("condition", simulated ? "simulated device (docs/device.md): no physical item was received"
                                    : "as mounted on the rig; no condition recorded by the rig");
  h += "</table>\n<h2>4. Dates</h2>\n<table class=\"fields\">\n";
  h += Field("item received", "not recorded by the rig (the item is mounted on it)");
  h += Field("campaign submitted", DateOr(in.submitted_unix_s));
  h += Field("measurements", DateOr(in.started_unix_s) + " to " + DateOr(in.finished_unix_s));
  h += Field("report issued", kIssuedMark);
  h += "</table>\n";
  h += MethodSection(in);

  h += "<h2>6. Conditions</h2>\n<p>";
  h += simulated ? "Simulated: the twin's platform, servo loop and device model; no environmental conditions "
                   "(temperature, vibration) apply. Servo rates are those of the rigs above, the pacing that of "
                   "section 5."
                 : "Environmental conditions are not recorded by the rig; the laboratory records them separately.";
  h += "</p>\n<h2>7. Reference and traceability</h2>\n<p>The reference of a cone is the platform's tilt from "
       "the forward kinematics of its measured leg lengths, of a turntable swing the turntable's measured axis "
       "angle, each at the rig's servo rate; the reference's uncertainty (encoder resolution through the "
       "kinematics) and the time skew between reference and device samples are terms of the budget below.</p>\n"
       "<table class=\"fields\">\n";
  for (const RigDescription& r : in.rigs) {
    h += Field("traceability, rig " + r.rig_id,
               r.backend == "twin" ? "none: the rig is a simulation" +
                                         (r.traceability.empty() ? std::string()
                                                                 : " (its configuration states, for the rig it stands "
                                                                   "for: " + H(r.traceability) + ")")
                                   : OrNotStated(r.traceability, "RigConfig.traceability"));
  }
  h += "</table>\n";
  h += ResultsSection(in);
  h += "<h2>9. Measurement uncertainty</h2>\n<p>Each figure carries its standard uncertainty combined from "
       "the fit's covariance (or the repeatability over replicates, whichever is larger), the reference "
       "pose and the time skew between pose and device samples (JCGM 100, docs/analysis.md). The expanded "
       "uncertainty U = k·u, k from Student's t for the Welch–Satterthwaite effective degrees of freedom "
       "at a coverage probability of about 95 %, given with each figure. The drift and offset intervals of a "
       "point of one replicate (n = 1) are understated (its own filter state and gyro bias are not in them, "
       "docs/analysis.md): state drifts and offsets from replicated points.</p>\n";
  std::string deviation_text;
  if (!complete) deviation_text += "the campaign did not finish (see above). ";
  if (!deviations.empty()) {
    deviation_text += "A drift protocol shorter than the method's (a settle of five filter time constants, a window "
                      "covering 10 s): " + H(deviations) + "; their drifts and offsets include the filter's transient. ";
  }
  h += "<h2>10. Statements</h2>\n<p>The results relate only to the item" + std::string(serials.size() > 1 ? "s" : "") +
       " calibrated, under the conditions stated. This report shall not be reproduced except in full. Deviations "
       "from the method: " + (deviation_text.empty() ? std::string("none recorded.") : deviation_text) +
       " Adjustment or repair of the item: none made by the laboratory. Statement of conformity: none requested, "
       "none made.</p>\n";
  h += "<h2>11. Software</h2>\n<table class=\"fields\">\n";
  h += Field("method and report", "conelab " + std::string(CONELAB_VERSION) + " (docs/analysis.md of that version)");
  for (const RigDescription& r : in.rigs) h += Field("rig " + r.rig_id, "conelab " + H(r.version));
  h += "</table>\n<h2>12. Authorisation</h2>\n<table class=\"fields sign\">\n";
  h += Field("authorised by (name, function)",
             draft ? "<span class=\"missing\">not authorised: a draft</span>" : H(in.authorized_by));
  h += Field("signature", "&nbsp;");
  h += "</table>\n<p class=\"end\">End of report <span class=\"id\">" + std::string(kIdMark) + "</span></p>\n";
  h += "</body>\n</html>\n";

  // The id digests everything the report says, its issue time included.
  for (size_t at = h.find(kIssuedMark); at != std::string::npos; at = h.find(kIssuedMark, at + in.issued_utc.size())) {
    h.replace(at, std::string(kIssuedMark).size(), H(in.issued_utc));
  }
  Report report;
  report.id = "CR-" + in.campaign_id + "-" + Fnv1a64Hex(h).substr(0, 8);
  for (size_t at = h.find(kIdMark); at != std::string::npos; at = h.find(kIdMark, at + report.id.size())) {
    h.replace(at, std::string(kIdMark).size(), H(report.id));
  }
  report.html = std::move(h);
  return report;
}

bool HasResults(const ReportInput& in) {
  return std::any_of(in.points.begin(), in.points.end(), [](const v1::PointResult& p) { return p.stats_size() > 0; });
}

Status WriteFileAtomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".part";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return InvalidArgument("--out: cannot write " + path + ": " + std::strerror(errno));
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      return InvalidArgument("--out: writing " + path + " failed: " + std::strerror(errno));
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    return InvalidArgument("--out: cannot write " + path + ": " + why);
  }
  return Status::Ok();
}

namespace {

std::string FindChromium() {
  if (const char* env = std::getenv("CONELAB_CHROMIUM"); env != nullptr && *env != '\0') return env;
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path != nullptr ? path : "/usr/bin:/bin");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
      const std::string candidate = dir + "/" + name;
      if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    }
  }
  return "";
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The PDF's /CreationDate and /ModDate set to `date` ("D:YYYYMMDDHHMMSS+00'00'"), in place: the
// same length as Chromium's own, so the cross-reference offsets stay right.
void PinDates(std::string* pdf, const std::string& date) {
  for (const std::string key : {"/CreationDate (", "/ModDate ("}) {
    for (size_t at = pdf->find(key); at != std::string::npos; at = pdf->find(key, at + 1)) {
      const size_t start = at + key.size();
      const size_t end = pdf->find(')', start);
      if (end != std::string::npos && end - start == date.size()) pdf->replace(start, date.size(), date);
    }
  }
}

}  // namespace

Status PrintPdf(const std::string& html, const std::string& pdf_path, int64_t issued_unix_s) {
  const std::string chromium = FindChromium();
  if (!chromium.empty() && ::access(chromium.c_str(), X_OK) != 0) {
    return Unavailable("cannot run " + chromium + " ($CONELAB_CHROMIUM): not an executable file");
  }
  if (chromium.empty()) {
    return Unavailable("a PDF is printed by headless Chromium, and none is installed (deploy/setup.sh installs "
                       "Debian's chromium; or set CONELAB_CHROMIUM); --out FILE.html needs none");
  }
  const char* tmp_root = std::getenv("TMPDIR");
  std::string dir_template = std::string(tmp_root != nullptr && *tmp_root != '\0' ? tmp_root : "/tmp") + "/conelab-report-XXXXXX";
  if (::mkdtemp(dir_template.data()) == nullptr) return Unavailable("cannot make a temporary directory: " + std::string(std::strerror(errno)));
  const std::string dir = dir_template;
  struct Cleanup {
    std::string dir;
    ~Cleanup() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  } cleanup{dir};
  const std::string html_path = dir + "/report.html", out_path = dir + "/report.pdf", log_path = dir + "/chromium.log";
  if (Status s = WriteFileAtomically(html_path, html); !s.ok()) return s;

  // No network (the page has no external resource and no script; the browser's own services
  // are off), a profile of its own that is thrown away. (Chromium does not print with
  // --blink-settings=scriptEnabled=false.)
  std::vector<std::string> args = {chromium,
                                   "--headless=new",
                                   "--no-sandbox",
                                   "--disable-gpu",
                                   "--no-first-run",
                                   "--no-default-browser-check",
                                   "--disable-extensions",
                                   "--disable-sync",
                                   "--disable-background-networking",
                                   "--disable-component-update",
                                   "--disable-default-apps",
                                   "--disable-domain-reliability",
                                   "--user-data-dir=" + dir + "/profile",
                                   "--no-pdf-header-footer",
                                   "--print-to-pdf=" + out_path,
                                   "file://" + html_path};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) return Unavailable("cannot start " + chromium + ": " + std::strerror(errno));
  if (pid == 0) {
    const int log = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (log >= 0) {
      ::dup2(log, 1);
      ::dup2(log, 2);
    }
    ::setpgid(0, 0);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-pid, SIGKILL);
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return Status(StatusCode::kDeadlineExceeded, chromium + " did not print the report within 120 s");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(-pid, SIGKILL);  // any helper process it left behind
  std::string pdf = ReadFile(out_path);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || pdf.rfind("%PDF-", 0) != 0) {
    std::string log = ReadFile(log_path);
    if (log.size() > 600) log = "…" + log.substr(log.size() - 600);
    return Internal(chromium + " did not print the report (exit " +
                    std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + "): " + log);
  }
  std::tm tm{};
  const std::time_t t = static_cast<std::time_t>(issued_unix_s);
  gmtime_r(&t, &tm);
  char date[40];
  std::strftime(date, sizeof date, "D:%Y%m%d%H%M%S+00'00'", &tm);
  PinDates(&pdf, date);
  return WriteFileAtomically(pdf_path, pdf);
}

}  // namespace conelab::report
