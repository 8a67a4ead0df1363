#include "clients/cpp/report/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

#include "core/common/format.h"

namespace conelab::report {
namespace {

constexpr double kLeft = 72, kRight = 16, kBottom = 44;
constexpr double kLegendRow = 13;  // px per legend row

std::string Format(const char* format, double v) {
  char text[64];
  std::snprintf(text, sizeof text, format, v);
  std::string s = text;
  // No "-0" or "-0.00": a zero is a zero.
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

struct Scale {
  double lo, hi;
  bool log;
  double px_lo, px_hi;
  double operator()(double v) const {
    const double a = log ? std::log10(v) : v, b = log ? std::log10(lo) : lo, c = log ? std::log10(hi) : hi;
    return px_lo + (a - b) / (c - b) * (px_hi - px_lo);
  }
};

// A step of 1, 2, 2.5 or 5 times a power of ten near `raw`.
double NiceStep(double raw) {
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 2.5, 5.0}) {
    if (raw <= m * p * 1.0000001) return m * p;
  }
  return 10.0 * p;
}

struct Ticks {
  std::vector<double> at;
  std::vector<std::string> labels;
};

Ticks LinearTicks(double* lo, double* hi) {
  double span = *hi - *lo;
  if (!(span > 1e-12 * std::max(1.0, std::max(std::fabs(*lo), std::fabs(*hi))))) {
    const double pad = std::max(std::fabs(*lo) * 0.01, 1e-3);
    *lo -= pad;
    *hi += pad;
    span = *hi - *lo;
  }
  const double step = NiceStep(span / 5.0);
  *lo = std::floor(*lo / step + 1e-9) * step;
  *hi = std::ceil(*hi / step - 1e-9) * step;
  const double mantissa = step / std::pow(10.0, std::floor(std::log10(step)));
  // 0.25 needs two decimals, 2.5 one, 25 none.
  const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)) +
                                       (std::fabs(mantissa - 2.5) < 1e-6 ? 1 : 0));
  Ticks t;
  const int n = static_cast<int>(std::lround((*hi - *lo) / step));
  for (int i = 0; i <= n; ++i) {
    const double v = *lo + i * step;
    t.at.push_back(v);
    t.labels.push_back(FormatFixed(std::fabs(v) < step * 1e-9 ? 0.0 : v, decimals));
  }
  return t;
}

// The 1-2-5 steps of a log axis: ..., 0.5, 1, 2, 5, 10, ...
double StepAtOrBelow(double v) {
  const double decade = std::pow(10.0, std::floor(std::log10(v) + 1e-9));
  for (const double m : {5.0, 2.0, 1.0}) {
    if (m * decade <= v * (1.0 + 1e-9)) return m * decade;
  }
  return decade;
}
double NextStep(double step) {
  const double decade = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double m = step / decade;
  return m < 1.5 ? 2.0 * decade : m < 3.5 ? 5.0 * decade : 10.0 * decade;
}
double PreviousStep(double step) {
  const double decade = std::pow(10.0, std::floor(std::log10(step) + 1e-9));
  const double m = step / decade;
  return m < 1.5 ? 0.5 * decade : m < 3.5 ? decade : 2.0 * decade;
}

// From the 1-2-5 step at or below the data to the one at or above it (a single frequency gets a
// step on either side), every step labelled.
Ticks LogTicks(double* lo, double* hi) {
  const double data_hi = *hi;
  *lo = StepAtOrBelow(*lo);
  double top = StepAtOrBelow(data_hi);
  if (top < data_hi * (1.0 - 1e-9)) top = NextStep(top);
  *hi = top;
  if (*hi <= *lo * (1.0 + 1e-9)) {
    *lo = PreviousStep(*lo);
    *hi = NextStep(*hi);
  }
  Ticks t;
  for (double v = *lo; v <= *hi * (1.0 + 1e-9); v = NextStep(v)) {
    t.at.push_back(v);
    t.labels.push_back(Format("%g", v));
  }
  return t;
}

}  // namespace

std::string EscapeXml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Coord(double v) { return Format("%.2f", v); }

std::string RenderSvg(const PlotSpec& spec) {
  const double w = spec.width_px, h = spec.height_px;
  // The finite points of every series, in ascending x.
  struct Point {
    double x, y, u;
  };
  std::vector<std::vector<Point>> series;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double xlo = kInf, xhi = -kInf, ylo = kInf, yhi = -kInf;
  for (const PlotSeries& s : spec.series) {
    std::vector<Point> points;
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      const double u = i < s.u.size() && std::isfinite(s.u[i]) ? std::fabs(s.u[i]) : 0.0;
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || (spec.log_x && !(s.x[i] > 0.0))) continue;
      points.push_back({s.x[i], s.y[i], u});
      xlo = std::min(xlo, s.x[i]);
      xhi = std::max(xhi, s.x[i]);
      ylo = std::min(ylo, s.y[i] - u);
      yhi = std::max(yhi, s.y[i] + u);
    }
    std::stable_sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.x < b.x; });
    series.push_back(std::move(points));
  }

  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" + Coord(w) +
                    "\" height=\"" + Coord(h) + "\" viewBox=\"0 0 " + Coord(w) + " " + Coord(h) +
                    "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg += "<title>" + EscapeXml(spec.title) + "</title>\n";
  svg += "<text x=\"" + Coord(w / 2) + "\" y=\"16\" text-anchor=\"middle\" font-size=\"13\" font-weight=\"bold\">" +
         EscapeXml(spec.title) + "</text>\n";
  // Legend: rows under the title, a new row when the next label would run past the frame.
  std::string legend;
  double lx = kLeft, ly = 25;
  for (const PlotSeries& s : spec.series) {
    const double width = 26 + 6.2 * static_cast<double>(s.label.size());
    if (lx > kLeft && lx + width > w - kRight) {
      lx = kLeft;
      ly += kLegendRow;
    }
    legend += "<rect x=\"" + Coord(lx) + "\" y=\"" + Coord(ly) + "\" width=\"14\" height=\"9\" fill=\"" +
              EscapeXml(s.color) + "\" fill-opacity=\"0.25\" stroke=\"" + EscapeXml(s.color) + "\"/>";
    legend += "<text x=\"" + Coord(lx + 18) + "\" y=\"" + Coord(ly + 8) + "\">" + EscapeXml(s.label) + "</text>\n";
    lx += width;
  }
  const double top = ly + 21;
  const double x0 = kLeft, x1 = w - kRight, y0 = h - kBottom, y1 = top;
  svg += "<rect x=\"" + Coord(x0) + "\" y=\"" + Coord(y1) + "\" width=\"" + Coord(x1 - x0) + "\" height=\"" +
         Coord(y0 - y1) + "\" fill=\"none\" stroke=\"#888\"/>\n";
  // Axis labels.
  svg += "<text x=\"" + Coord((x0 + x1) / 2) + "\" y=\"" + Coord(h - 8) + "\" text-anchor=\"middle\">" +
         EscapeXml(spec.x_label) + "</text>\n";
  svg += "<text transform=\"translate(14," + Coord((y0 + y1) / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         EscapeXml(spec.y_label) + "</text>\n";
  if (!(xlo <= xhi)) {
    svg += "<text x=\"" + Coord((x0 + x1) / 2) + "\" y=\"" + Coord((y0 + y1) / 2) +
           "\" text-anchor=\"middle\" fill=\"#666\">no data</text>\n</svg>\n";
    return svg;
  }
  if (!spec.log_x && !(xhi > xlo)) {
    xlo -= 0.5;
    xhi += 0.5;
  }
  const Ticks xt = spec.log_x ? LogTicks(&xlo, &xhi) : LinearTicks(&xlo, &xhi);
  const Ticks yt = LinearTicks(&ylo, &yhi);
  const Scale sx{xlo, xhi, spec.log_x, x0, x1};
  const Scale sy{ylo, yhi, false, y0, y1};
  svg += "<g stroke=\"#ddd\">";
  for (const double v : xt.at) svg += "<line x1=\"" + Coord(sx(v)) + "\" y1=\"" + Coord(y0) + "\" x2=\"" + Coord(sx(v)) + "\" y2=\"" + Coord(y1) + "\"/>";
  for (const double v : yt.at) svg += "<line x1=\"" + Coord(x0) + "\" y1=\"" + Coord(sy(v)) + "\" x2=\"" + Coord(x1) + "\" y2=\"" + Coord(sy(v)) + "\"/>";
  svg += "</g>\n<g fill=\"#333\">";
  for (size_t i = 0; i < xt.at.size(); ++i) {
    svg += "<text x=\"" + Coord(sx(xt.at[i])) + "\" y=\"" + Coord(y0 + 14) + "\" text-anchor=\"middle\">" +
           xt.labels[i] + "</text>";
  }
  for (size_t i = 0; i < yt.at.size(); ++i) {
    svg += "<text x=\"" + Coord(x0 - 5) + "\" y=\"" + Coord(sy(yt.at[i]) + 4) + "\" text-anchor=\"end\">" +
           yt.labels[i] + "</text>";
  }
  svg += "</g>\n" + legend;

  for (size_t k = 0; k < series.size(); ++k) {
    const std::vector<Point>& p = series[k];
    const std::string color = EscapeXml(spec.series[k].color);
    if (p.empty()) continue;
    svg += "<g class=\"series\" data-label=\"" + EscapeXml(spec.series[k].label) + "\">";
    if (p.size() >= 2) {
      std::string band;
      for (const Point& q : p) band += Coord(sx(q.x)) + "," + Coord(sy(q.y + q.u)) + " ";
      for (auto q = p.rbegin(); q != p.rend(); ++q) band += Coord(sx(q->x)) + "," + Coord(sy(q->y - q->u)) + " ";
      band.pop_back();
      svg += "<polygon points=\"" + band + "\" fill=\"" + color + "\" fill-opacity=\"0.10\" stroke=\"none\"/>";
      std::string line;
      for (const Point& q : p) line += Coord(sx(q.x)) + "," + Coord(sy(q.y)) + " ";
      line.pop_back();
      svg += "<polyline points=\"" + line + "\" fill=\"none\" stroke=\"" + color + "\" stroke-width=\"1.5\"/>";
    }
    for (const Point& q : p) {
      const std::string cx = Coord(sx(q.x));
      if (q.u > 0.0) {
        svg += "<line x1=\"" + cx + "\" y1=\"" + Coord(sy(q.y - q.u)) + "\" x2=\"" + cx + "\" y2=\"" +
               Coord(sy(q.y + q.u)) + "\" stroke=\"" + color + "\"/>";
      }
      svg += "<circle cx=\"" + cx + "\" cy=\"" + Coord(sy(q.y)) + "\" r=\"3\" fill=\"" + color + "\"/>";
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace conelab::report
