#include "reodesic/viz/curve_plot.h"

#include <algorithm>
#include <cmath>

#include <fmt/core.h>

#include "reodesic/core/errors.h"
#include "reodesic/viz/html_report.h"

namespace reodesic {
namespace {

// Distinguishable colours (Okabe-Ito, then Tableau), cycled; every fourth series dashed, and each
// round of the palette the other way round.
const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
                          "#000000", "#8C564B", "#7F7F7F", "#BCBD22", "#17BECF", "#F0E442"};

}  // namespace

std::vector<double> mean_curve(const std::vector<std::vector<double>>& curves) {
  if (curves.empty()) return {};
  std::vector<double> mean(curves.front().size(), 0.0);
  for (const auto& c : curves) {
    if (c.size() != mean.size()) throw InvalidInputError("mean_curve: curves of different lengths");
    for (std::size_t i = 0; i < c.size(); ++i) mean[i] += c[i];
  }
  for (double& m : mean) m /= static_cast<double>(curves.size());
  return mean;
}

std::string error_fraction_svg(const std::string& title, const std::vector<double>& thresholds,
                               const std::vector<CurveSeries>& series) {
  if (thresholds.size() < 2) throw InvalidInputError("error_fraction_svg: need at least two thresholds");
  for (const CurveSeries& s : series) {
    if (s.fractions.size() != thresholds.size())
      throw InvalidInputError("error_fraction_svg: series '" + s.name + "' has " + std::to_string(s.fractions.size()) +
                              " values for " + std::to_string(thresholds.size()) + " thresholds");
    for (double f : s.fractions)
      if (!std::isfinite(f)) throw InvalidInputError("error_fraction_svg: series '" + s.name + "' has a non-finite value");
  }
  const double W = 760, H = 480, left = 70, right = 230, top = 46, bottom = 60;
  const double pw = W - left - right, ph = H - top - bottom;
  const double x0 = thresholds.front(), x1 = thresholds.back();
  auto X = [&](double t) { return left + pw * (t - x0) / (x1 - x0); };
  auto Y = [&](double f) { return top + ph * (1.0 - std::clamp(f, 0.0, 1.0)); };
  std::string svg = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" viewBox=\"0 0 {} {}\" "
      "font-family=\"Helvetica, Arial, sans-serif\" font-size=\"13\">\n"
      "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      "<text x=\"{}\" y=\"26\" font-size=\"16\" font-weight=\"bold\">{}</text>\n",
      W, H, W, H, left, escape_html(title));
  // Grid and ticks: x every 0.05, y every 0.1.
  for (int k = 0; k <= 10; ++k) {
    const double f = k / 10.0;
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#e4e4e4\"/>\n", left, Y(f),
                       left + pw, Y(f));
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:.1f}</text>\n", left - 6, Y(f) + 4, f);
  }
  for (double t = x0; t <= x1 + 1e-12; t += 0.05) {
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#e4e4e4\"/>\n", X(t), top,
                       X(t), top + ph);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{:.2f}</text>\n", X(t), top + ph + 18, t);
  }
  svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"#444\"/>\n", left, top, pw, ph);
  svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">geodesic error / sqrt(target area)</text>\n",
                     left + pw / 2, H - 16);
  svg += fmt::format("<text transform=\"translate(18 {:.1f}) rotate(-90)\" text-anchor=\"middle\">share of truth lines within</text>\n",
                     top + ph / 2);
  for (std::size_t s = 0; s < series.size(); ++s) {
    constexpr std::size_t kCount = sizeof(kColours) / sizeof(kColours[0]);
    const char* colour = kColours[s % kCount];
    // Each round of the palette swaps solid and dashed, so no two series look alike (13 ablation rows).
    const bool dashed = (s % 4 == 3) != ((s / kCount) % 2 == 1);
    const char* dash = dashed ? " stroke-dasharray=\"6 3\"" : "";
    std::string points;
    for (std::size_t i = 0; i < thresholds.size(); ++i)
      points += fmt::format("{:.1f},{:.1f} ", X(thresholds[i]), Y(series[s].fractions[i]));
    svg += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"{}/>\n", points, colour, dash);
    const double ly = top + 8 + 20.0 * static_cast<double>(s);
    svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"2\"{}/>\n",
                       left + pw + 14, ly, left + pw + 40, ly, colour, dash);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", left + pw + 46, ly + 4, escape_html(series[s].name));
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace reodesic
