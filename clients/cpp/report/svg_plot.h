// A small, deterministic SVG plotter for calibration reports: quantities against frequency on a
// logarithmic axis, each series with markers, a line and its expanded-uncertainty band. The same
// input gives the same bytes (fixed number formatting, no time, no randomness), so a report that
// embeds these plots is byte-stable.
#pragma once

#include <string>
#include <vector>

namespace conelab::report {

struct PlotSeries {
  std::string label;
  std::string color;        // CSS colour, e.g. "#1f5fa8"
  std::vector<double> x;    // sorted ascending by the caller or not: drawn in the given order
  std::vector<double> y;
  std::vector<double> u;    // half-width of the band around y (expanded U); empty: no band
};

struct PlotSpec {
  std::string title;
  std::string x_label;      // with its unit, "frequency [Hz]"
  std::string y_label;      // with its unit, "S [dB]"
  bool log_x = true;
  int width_px = 620;
  int height_px = 300;
  std::vector<PlotSeries> series;
};

// The plot as an <svg> element (no XML prolog: it is inlined in HTML). Non-finite values are
// left out; a plot with no finite point says so in its frame.
std::string RenderSvg(const PlotSpec& spec);

// Text for XML/HTML content and attributes (&, <, >, ").
std::string EscapeXml(const std::string& text);

// A number in a fixed, locale-free format for SVG coordinates ("%.2f" without a negative zero).
std::string Coord(double v);

}  // namespace conelab::report
