// The calibration report's pieces: the SVG plotter's axes and its determinism, the report's
// formatting of a value with its uncertainty, and the UTC times it prints and parses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <regex>

#include "clients/cpp/report/calibration_report.h"
#include "clients/cpp/report/svg_plot.h"

namespace conelab::report {
namespace {

std::vector<std::string> TickLabels(const std::string& svg, const std::string& anchor) {
  std::vector<std::string> labels;
  const std::regex tick("text-anchor=\"" + anchor + "\">([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator(); ++it) {
    labels.push_back((*it)[1]);
  }
  return labels;
}

PlotSpec Phase() {
  PlotSpec spec;
  spec.title = "phase, roll";
  spec.x_label = "frequency [Hz]";
  spec.y_label = "phase [deg]";
  spec.series.push_back({"classical cone", "#1f5fa8", {0.1, 1.0, 4.0}, {-1.0, -40.0, -114.9}, {0.2, 0.5, 1.2}});
  return spec;
}

TEST(SvgPlot, TicksAreRoundNumbersThatCoverTheDataAndItsBand) {
  // GIVEN phases from -116.1 (with U) to -0.8 on 0.1 to 4 Hz
  const std::string svg = RenderSvg(Phase());
  // THEN the y ticks are steps of 25 without decimals, the x ticks 1-2-5 per decade to 10 Hz
  const std::vector<std::string> y = TickLabels(svg, "end");
  EXPECT_EQ(y, (std::vector<std::string>{"-125", "-100", "-75", "-50", "-25", "0"}));
  const std::vector<std::string> x = TickLabels(svg, "middle");
  // (the title and axis labels are centred too: the first is the title, the rest after it)
  // 1-2-5 steps from the one at or below 0.1 Hz to the one at or above 4 Hz: 0.1 ... 5
  for (const char* label : {"0.1", "0.2", "0.5", "1", "2", "5"}) {
    EXPECT_NE(std::find(x.begin(), x.end(), label), x.end()) << label;
  }
  EXPECT_EQ(std::find(x.begin(), x.end(), "10"), x.end());
}

TEST(SvgPlot, OneFrequencyGetsAStepOnEitherSide) {
  PlotSpec spec = Phase();
  spec.series[0].x = {1.0};
  spec.series[0].y = {-10.0};
  spec.series[0].u = {0.5};
  const std::vector<std::string> x = TickLabels(RenderSvg(spec), "middle");
  for (const char* label : {"0.5", "1", "2"}) EXPECT_NE(std::find(x.begin(), x.end(), label), x.end()) << label;
}

TEST(SvgPlot, SameInputSameBytes) {
  EXPECT_EQ(RenderSvg(Phase()), RenderSvg(Phase()));
}

TEST(SvgPlot, NonFiniteValuesAreLeftOutAndNoDataSaysSo) {
  PlotSpec spec = Phase();
  spec.series[0].y[1] = std::numeric_limits<double>::quiet_NaN();
  const std::string svg = RenderSvg(spec);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
  EXPECT_EQ(svg.find("inf"), std::string::npos);
  // Two circles: the NaN point is not drawn.
  size_t circles = 0;
  for (size_t at = svg.find("<circle"); at != std::string::npos; at = svg.find("<circle", at + 1)) ++circles;
  EXPECT_EQ(circles, 2u);
  spec.series[0].y.assign(3, std::numeric_limits<double>::infinity());
  EXPECT_NE(RenderSvg(spec).find(">no data<"), std::string::npos);
}

TEST(SvgPlot, TextIsEscaped) {
  PlotSpec spec = Phase();
  spec.title = "S <roll> & \"pitch\"";
  const std::string svg = RenderSvg(spec);
  EXPECT_NE(svg.find("S &lt;roll&gt; &amp; &quot;pitch&quot;"), std::string::npos);
  EXPECT_EQ(svg.find("<roll>"), std::string::npos);
}

TEST(SvgPlot, AFlatSeriesStillHasAScale) {
  PlotSpec spec = Phase();
  spec.series[0].y = {0.0, 0.0, 0.0};
  spec.series[0].u = {};
  const std::string svg = RenderSvg(spec);
  EXPECT_GE(TickLabels(svg, "end").size(), 3u);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(IsoUtc, RoundTripsAndRefusesWhatIsNotADate) {
  EXPECT_EQ(IsoUtc(0.0), "1970-01-01T00:00:00Z");
  EXPECT_EQ(IsoUtc(1766484000.9), "2025-12-23T10:00:00Z");
  StatusOr<int64_t> t = ParseIsoUtc("2025-12-23T10:00:00Z");
  ASSERT_TRUE(t.ok());
  EXPECT_EQ(*t, 1766484000);
  EXPECT_EQ(IsoUtc(static_cast<double>(*ParseIsoUtc("2028-02-29T23:59:59Z"))), "2028-02-29T23:59:59Z");
  for (const char* bad : {"2026-02-30T10:00:00Z", "2027-02-29T00:00:00Z", "2026-13-01T00:00:00Z",
                          "2026-12-23 10:00:00Z", "2026-12-23T10:00:00", "2026-12-23T24:00:00Z",
                          "1969-12-31T23:59:59Z", "yesterday", ""}) {
    EXPECT_FALSE(ParseIsoUtc(bad).ok()) << bad;
  }
}

TEST(CalibrationReport, SameInputSameBytesAndAReissueIsAnotherReport) {
  ReportInput in;
  in.campaign_id = "cmp-1";
  in.campaign_name = "n";
  in.state = "finished";
  in.issued_utc = "2026-12-23T10:00:00Z";
  v1::PointResult p;
  p.set_motion("classical");
  p.set_freq_hz(1.0);
  v1::AxisStatistics* s = p.add_stats();
  s->set_axis("roll");
  s->set_freq_hz(1.0);
  s->set_replicates(5);
  s->set_sensitivity_db(-0.123456);
  s->mutable_uncertainty()->mutable_sensitivity_db()->set_expanded(0.0123);
  in.points.push_back(p);
  const Report a = RenderReport(in);
  EXPECT_EQ(RenderReport(in).html, a.html);
  // U to two significant digits, the value to the same place (JCGM 100 7.2.6).
  EXPECT_NE(a.html.find("<td>-0.123 ± 0.012 <span class=\"k\">k 0.00</span></td>"), std::string::npos);
  // Issued again at another time: another report, with another id (ISO/IEC 17025 7.8.8)
  in.issued_utc = "2027-01-01T00:00:00Z";
  const Report b = RenderReport(in);
  EXPECT_NE(b.id, a.id);
  EXPECT_NE(b.html, a.html);
  in.authorized_by = "A. Metrologist";
  EXPECT_NE(RenderReport(in).id, a.id);
  EXPECT_EQ(a.id.rfind("CR-cmp-1-", 0), 0u);
  EXPECT_EQ(a.id.size(), std::string("CR-cmp-1-").size() + 8);
}

TEST(CalibrationReport, AnUncertaintyThatRoundsUpKeepsTwoSignificantDigits) {
  // GIVEN U = 0.0996 (two significant digits: 0.10, not 0.100) and U = 0.00996 (0.010)
  ReportInput in;
  in.campaign_id = "cmp-1";
  in.state = "finished";
  v1::PointResult p;
  p.set_motion("classical");
  p.set_freq_hz(1.0);
  for (const auto& [axis, u] : {std::pair<const char*, double>{"roll", 0.0996}, {"pitch", 0.00996}}) {
    v1::AxisStatistics* s = p.add_stats();
    s->set_axis(axis);
    s->set_replicates(5);
    s->set_sensitivity_db(-1.23456);
    s->mutable_uncertainty()->mutable_sensitivity_db()->set_expanded(u);
  }
  in.points.push_back(p);
  const std::string html = RenderReport(in).html;
  EXPECT_NE(html.find("<td>-1.23 ± 0.10 <span"), std::string::npos);
  EXPECT_NE(html.find("<td>-1.235 ± 0.010 <span"), std::string::npos);
  EXPECT_EQ(html.find("± 0.100 "), std::string::npos);
}

}  // namespace
}  // namespace conelab::report
