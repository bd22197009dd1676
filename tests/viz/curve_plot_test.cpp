// The error-fraction plot: one curve per series, escaped labels, points inside the plot box, and clear
// errors for malformed input.
#include <cmath>
#include <regex>
#include <set>

#include <gtest/gtest.h>

#include "reodesic/core/errors.h"
#include "reodesic/viz/curve_plot.h"

namespace reodesic {
namespace {

int count(const std::string& s, const std::string& what) {
  int n = 0;
  for (std::size_t p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}

TEST(CurvePlot, OneCurvePerSeriesWithEscapedLabels) {
  const std::vector<double> t{0.0, 0.05, 0.1, 0.15, 0.2, 0.25};
  const std::vector<CurveSeries> series{{"default", {0.1, 0.6, 0.9, 1.0, 1.0, 1.0}},
                                        {"M = 7 & <no flip>", {0.0, 0.2, 0.4, 0.5, 0.6, 0.7}}};
  const std::string svg = error_fraction_svg("scape: ablation", t, series);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_EQ(count(svg, "<polyline"), 2);
  EXPECT_NE(svg.find("M = 7 &amp; &lt;no flip&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<no flip>"), std::string::npos);
  // Every polyline point lies inside the plot rectangle; a fraction of 1 is at its top, 0 at its bottom.
  const std::regex rect("<rect x=\"([0-9.]+)\" y=\"([0-9.]+)\" width=\"([0-9.]+)\" height=\"([0-9.]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, rect));
  const double x0 = std::stod(m[1]), y0 = std::stod(m[2]), w = std::stod(m[3]), h = std::stod(m[4]);
  const std::regex point("([0-9.]+),([0-9.]+) ");
  int points = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), point); it != std::sregex_iterator(); ++it) {
    const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
    EXPECT_GE(x, x0 - 0.05);
    EXPECT_LE(x, x0 + w + 0.05);
    EXPECT_GE(y, y0 - 0.05);
    EXPECT_LE(y, y0 + h + 0.05);
    ++points;
  }
  EXPECT_EQ(points, 12);
  EXPECT_NE(svg.find(",46.0 "), std::string::npos);  // fraction 1 on the top edge (y0 = 46)
}

// The ablation plots 13 series, more than the palette's 12 colours: no two may look alike.
TEST(CurvePlot, EverySeriesOfALongListHasItsOwnStyle) {
  const std::vector<double> t{0.0, 0.25};
  std::vector<CurveSeries> series;
  for (int k = 0; k < 24; ++k) {
    std::string name = std::to_string(k);
    name.insert(0, 1, 's');
    series.push_back({name, {0.0, 1.0}});
  }
  const std::string svg = error_fraction_svg("many", t, series);
  const std::regex line("<polyline points=\"[^\"]*\" fill=\"none\" stroke=\"(#[0-9A-Fa-f]{6})\" stroke-width=\"2\"([^/]*)/>");
  std::set<std::string> styles;
  int lines = 0;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), line); it != std::sregex_iterator(); ++it, ++lines)
    styles.insert((*it)[1].str() + (*it)[2].str());
  EXPECT_EQ(lines, 24);
  EXPECT_EQ(styles.size(), 24u);  // 12 colours, each solid once and dashed once
}

TEST(CurvePlot, RejectsMalformedSeries) {
  const std::vector<double> t{0.0, 0.1, 0.2};
  EXPECT_THROW(error_fraction_svg("x", t, {{"short", {0.1, 0.2}}}), InvalidInputError);
  EXPECT_THROW(error_fraction_svg("x", t, {{"nan", {0.1, std::nan(""), 0.3}}}), InvalidInputError);
  EXPECT_THROW(error_fraction_svg("x", {0.0}, {}), InvalidInputError);
}

TEST(CurvePlot, MeanCurveAveragesPairs) {
  const auto m = mean_curve({{0.0, 0.5, 1.0}, {0.2, 0.7, 1.0}});
  ASSERT_EQ(m.size(), 3u);
  EXPECT_DOUBLE_EQ(m[0], 0.1);
  EXPECT_DOUBLE_EQ(m[1], 0.6);
  EXPECT_DOUBLE_EQ(m[2], 1.0);
  EXPECT_TRUE(mean_curve({}).empty());
  EXPECT_THROW(mean_curve({{0.1}, {0.1, 0.2}}), InvalidInputError);
}

}  // namespace
}  // namespace reodesic
