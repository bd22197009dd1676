#pragma once
// Evaluation of a map against ground truth: D_grd (the paper's Eq. 14), the error normalised by
// sqrt(area), the unmatched share and the error-fraction curve of Kim et al. 2011.
#include <filesystem>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "reodesic/core/mesh.h"

namespace reodesic {

// MAP: one line per source vertex, the 0-based target vertex or -1 (unmatched).
std::vector<int> read_map(const std::filesystem::path& path);
void write_map(const std::filesystem::path& path, const std::vector<int>& map);  // atomically
// TRUTH: lines "i j" (source vertex i corresponds to target vertex j); may be partial or many-to-many.
std::vector<std::pair<int, int>> read_truth(const std::filesystem::path& path);

struct EvalOptions {
  int curve_steps = 26;  // thresholds 0, 0.01, ..., 0.25 of sqrt(target area)
  double curve_max = 0.25;
};

struct EvalResult {
  double d_grd = 0;              // mean geodesic error over matched truth lines / target mean edge length
  double d_area = 0;             // the same mean error / sqrt(target area)
  double unmatched_share = 0;    // truth lines whose source vertex is unmatched (-1)
  int truth_lines = 0;
  int matched_lines = 0;
  std::vector<double> thresholds;  // error / sqrt(area) thresholds
  std::vector<double> fractions;   // share of ALL truth lines (unmatched count as failures) within
  std::vector<double> errors;      // per truth line geodesic error (input units); -1 where unmatched
};

// Geodesics are Dijkstra on the target's edge graph, one early-stopping run per distinct predicted
// vertex, in parallel. Throws InvalidInputError when an index is out of range for the source map or
// the target mesh.
EvalResult evaluate_map(const Mesh& target, const std::vector<int>& map,
                        const std::vector<std::pair<int, int>>& truth, const EvalOptions& options = {});
nlohmann::json to_json(const EvalResult& result, bool with_curve = true);

}  // namespace reodesic
