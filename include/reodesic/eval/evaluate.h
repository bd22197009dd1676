#pragma once
// Evaluation of a map against ground truth: D_grd (the paper's Eq. 14), the error normalised by
// sqrt(area), the unmatched share and the error-fraction curve of Kim et al. 2011.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reodesic/core/mesh.h"

namespace reodesic {

// MAP: one line per source vertex, the 0-based target vertex or -1 (unmatched). Line k (1-based)
// holds source vertex k - 1; empty lines are allowed only at the end of the file. Throws IOError when
// the file cannot be read, InvalidInputError (naming the file and line) for anything but one integer
// >= -1 per line, or for an empty file.
std::vector<int> read_map(const std::filesystem::path& path);
// Writes one target vertex (or -1) per line, atomically (write_file_atomically).
void write_map(const std::filesystem::path& path, const std::vector<int>& map);

// TRUTH: lines "i j" (source vertex i corresponds to target vertex j); may be partial or many-to-many.
// Entry k of the result comes from line k + 1 of the file (empty lines are allowed only at the end),
// so error messages can name the line. Throws IOError / InvalidInputError (file and line named) for
// anything but two non-negative integers per line, or for a file without lines.
std::vector<std::pair<int, int>> read_truth(const std::filesystem::path& path);

struct EvalOptions {
  int curve_steps = 26;  // thresholds 0, 0.01, ..., 0.25 of sqrt(target area) (Kim et al. 2011)
  double curve_max = 0.25;
  // Names used in error messages, e.g. the file names ("map.txt:17: target vertex 9000 is out of range").
  std::string map_name = "map";
  std::string truth_name = "truth";
};

struct EvalResult {
  double d_grd = 0;              // Eq. (14): mean geodesic error over measured lines / target mean edge length
  double d_area = 0;             // the same mean error / sqrt(target area)
  double mean_error = 0;         // the mean geodesic error itself, in input units
  double unmatched_share = 0;    // truth lines whose source vertex is unmatched (-1)
  double unreachable_share = 0;  // truth lines whose prediction lies on another component than the truth
  int truth_lines = 0;
  int matched_lines = 0;         // source vertex mapped (not -1)
  int unreachable_lines = 0;     // matched, but no path on the target between prediction and truth
  int measured_lines = 0;        // matched_lines - unreachable_lines: the lines the means are taken over
  double target_mean_edge_length = 0;  // rho of Eq. (14)
  double target_area = 0;
  std::vector<double> thresholds;  // error / sqrt(area) thresholds
  std::vector<double> fractions;   // share of ALL truth lines within each threshold; unmatched and
                                   // unreachable lines count as failures (their error is beyond any threshold)
  std::vector<double> errors;      // per truth line geodesic error (input units); -1 where unmatched,
                                   // +infinity where unreachable
};

// Geodesics are Dijkstra on the target's edge graph, one early-stopping run per distinct predicted
// vertex (it stops once every true vertex paired with that prediction is settled), in parallel and
// deterministic (each run writes its own truth lines; sums are taken in line order). No #V by #V table.
//
// A prediction on another connected component than its true vertex has no finite geodesic error: such
// a line is counted as unreachable, left out of the means (like an unmatched line) and counted as a
// failure at every threshold of the curve. When no line is measured the means are 0 and
// measured_lines is 0 (to_json then writes null), never NaN.
//
// Throws InvalidInputError when the truth is empty, a truth line's source vertex is beyond the map
// (the map is shorter than the source implied by the truth's largest source index; a longer map is
// accepted, since a partial truth need not name the last source vertices), a target index (in the map or the truth)
// is out of range for the target mesh, or the target has no edges or zero area. Messages name the
// file (options.map_name / truth_name) and line.
EvalResult evaluate_map(const Mesh& target, const std::vector<int>& map,
                        const std::vector<std::pair<int, int>>& truth, const EvalOptions& options = {});

// {"d_grd", "d_area", "mean_error", "unmatched_share", "unreachable_share", "truth_lines",
// "matched_lines", "unreachable_lines", "measured_lines", "target_mean_edge_length", "target_area"}
// and, with the curve, "curve": [{"threshold", "fraction"}, ...]. Means are null when nothing was measured.
nlohmann::json to_json(const EvalResult& result, bool with_curve = true);

// The curve as CSV, header "threshold,fraction", one row per threshold.
void write_curve_csv(const std::filesystem::path& path, const EvalResult& result);  // atomically

}  // namespace reodesic
