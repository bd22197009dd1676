#pragma once
// Seeing a map: a self-contained HTML report (both shapes side by side in 3D, linked cameras, colours
// carried from the source to the target through the map, the robust sparse matches, and with ground
// truth a per-vertex error heat map and the error-fraction curve), and coloured PLY meshes.
//
// The report embeds the JavaScript viewer (viewer/, three.js bundled by esbuild at build time) and the
// meshes as base64 typed arrays: it opens offline and fetches nothing.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "reodesic/core/mesh.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/match/matcher.h"

namespace reodesic {

// #V by 3 colours in [0, 1] that vary smoothly with position: each coordinate, centred on the
// bounding box and divided by its half extent, becomes one channel (x -> red, y -> green, z -> blue).
// A flat axis (zero extent) gives 0.5 on its channel.
// Text for HTML or SVG markup: & < > " as entities.
std::string escape_html(const std::string& text);

Eigen::MatrixXd position_colours(const Mesh& mesh);

// Colour transfer through `map` (per source vertex: its target vertex or -1). Target vertex t takes
// the colour of the lowest-numbered source vertex mapping to it (one source colour, not a mean: a mean
// of distant source points would be a meaningless muddy colour). Target vertices nothing maps to take
// the mean colour of their already coloured edge neighbours, in breadth-first layers from the mapped
// ones; those out of reach of every mapped vertex (another component) stay grey (0.5).
// Throws InvalidInputError when a map entry is out of range or source_colours' row count is not the
// map's length.
Eigen::MatrixXd transfer_colours(const Mesh& target, const std::vector<int>& map,
                                 const Eigen::MatrixXd& source_colours);

// The source's own colours as shown beside the transferred ones: position_colours with unmatched
// source vertices (-1 in `map`, or beyond its end) black.
Eigen::MatrixXd source_colours_with_unmatched(const Mesh& source, const std::vector<int>& map);

// Per target vertex error of an evaluation (result.errors, one per truth line), divided by
// sqrt(target area) like the curve's thresholds: at each truth line's TRUE target vertex j, the error
// of the prediction for its source vertex; the mean where several lines share j. NaN where no truth
// line names the vertex; +infinity where every line naming it is unmatched or unreachable (a failed
// line among measured ones is ignored in the mean).
std::vector<double> target_vertex_errors(int target_vertices, const std::vector<std::pair<int, int>>& truth,
                                         const EvalResult& result);

struct HtmlReportInput {
  const Mesh* source = nullptr;
  const Mesh* target = nullptr;
  const std::vector<int>* map = nullptr;              // per source vertex: target vertex or -1
  std::vector<std::pair<int, int>> robust;            // optional: robust sparse matches (source, target)
  const std::vector<double>* target_error = nullptr;  // optional: per target vertex (target_vertex_errors), or empty
  std::vector<double> curve_thresholds, curve_fractions;  // optional: the error-fraction curve
  std::string title;
};

// True when the viewer bundle was built into the library (node and npm were found at build time).
bool html_viewer_available();
// Throws Error saying that the viewer was not built (and how to build it) unless it is available.
void require_html_viewer();

// Writes one self-contained HTML file, atomically (write_file_atomically). Throws Error when the
// viewer was not built into this binary, InvalidInputError when source, target or map is missing or
// inconsistent (map entry out of range, a robust pair or target_error of the wrong size), IOError
// when the file cannot be written.
void write_html_report(const std::filesystem::path& path, const HtmlReportInput& input);

// Writes dir/source.ply and dir/target.ply (binary PLY) with per-vertex colours: the source by
// source_colours_with_unmatched, the target by transfer_colours. Creates `dir` if needed.
void write_coloured_meshes(const std::filesystem::path& dir, const Mesh& source, const Mesh& target,
                           const std::vector<int>& map);

// The sparse matches the dense map was drawn from, as (source, target) pairs: the polished samples
// when polishing ran (for a reflected twin the finalist's refined map was not used at all), else the
// final robust map (result.refined.robust).
std::vector<std::pair<int, int>> robust_pairs(const MatchResult& result);

// The demo's report for one pair: the map, its robust matches and, against `truth`, the error heat
// map and curve of `eval` (evaluate_map(target, result.map, truth)). Writes `path` and returns it as a
// string for the demo to print.
std::string write_demo_report(const std::filesystem::path& path, const Mesh& source, const Mesh& target,
                              const MatchResult& result, const std::vector<std::pair<int, int>>& truth,
                              const EvalResult& eval, const std::string& title);

}  // namespace reodesic
