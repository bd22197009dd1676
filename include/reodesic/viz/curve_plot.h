#pragma once
// Error-fraction curves (Kim et al. 2011) as a picture: an SVG line plot with one curve per series,
// x = geodesic error / sqrt(target area) in [0, 0.25], y = share of truth lines within it, a legend, a
// grid and labelled axes. The file is plain SVG 1.1 and opens in any browser or vector editor.
#include <string>
#include <vector>

namespace reodesic {

struct CurveSeries {
  std::string name;                 // legend label
  std::vector<double> fractions;    // one per threshold, in [0, 1]
};

// Throws InvalidInputError when a series' length differs from the thresholds' or a value is not
// finite. Names are XML-escaped.
std::string error_fraction_svg(const std::string& title, const std::vector<double>& thresholds,
                               const std::vector<CurveSeries>& series);

// The mean curve of several evaluations (each the same thresholds): the set's curve.
std::vector<double> mean_curve(const std::vector<std::vector<double>>& curves);

}  // namespace reodesic
