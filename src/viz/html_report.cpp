#include "reodesic/viz/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string_view>
#include <system_error>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "reodesic/core/errors.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/io/atomic_file.h"
#include "reodesic/io/mesh_io.h"

namespace reodesic {
namespace detail {
// Defined in the build folder's generated/viewer_bundle.cpp (viewer/bundle.cmake): the minified
// viewer, or an empty string when node/npm were missing at build time.
std::string viewer_bundle();
}  // namespace detail

namespace {

void check_map(const Mesh& target, const std::vector<int>& map) {
  for (std::size_t s = 0; s < map.size(); ++s)
    if (map[s] < -1 || map[s] >= target.num_vertices())
      throw InvalidInputError(fmt::format("map entry {} (source vertex {}) is out of range for a target of {} vertices",
                                          map[s], s, target.num_vertices()));
}

std::string base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* bytes = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t i = 0; i < size; i += 3) {
    const unsigned b0 = bytes[i], b1 = i + 1 < size ? bytes[i + 1] : 0, b2 = i + 2 < size ? bytes[i + 2] : 0;
    const unsigned triple = (b0 << 16) | (b1 << 8) | b2;
    out += kAlphabet[(triple >> 18) & 63];
    out += kAlphabet[(triple >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(triple >> 6) & 63] : '=';
    out += i + 2 < size ? kAlphabet[triple & 63] : '=';
  }
  return out;
}

template <typename T>
std::string base64(const std::vector<T>& values) {
  return base64(values.data(), values.size() * sizeof(T));
}

// Typed arrays in the page are little-endian views of these bytes (every browser platform is).
nlohmann::json shape_json(const Mesh& mesh, const Eigen::MatrixXd& colours) {
  std::vector<float> positions(3 * static_cast<std::size_t>(mesh.num_vertices()));
  std::vector<std::uint8_t> rgb(positions.size());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    for (int c = 0; c < 3; ++c) {
      positions[3 * v + c] = static_cast<float>(mesh.V(v, c));
      rgb[3 * v + c] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(colours(v, c), 0.0, 1.0)));
    }
  std::vector<std::uint32_t> indices(3 * static_cast<std::size_t>(mesh.num_faces()));
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) indices[3 * f + c] = static_cast<std::uint32_t>(mesh.F(f, c));
  return {{"vertices", mesh.num_vertices()},
          {"faces", mesh.num_faces()},
          {"positions", base64(positions)},
          {"indices", base64(indices)},
          {"colors", base64(rgb)}};
}

// Inside <script> elements "</" could close the element early; "<\/" means the same in JSON and JS.
std::string escape_for_script(std::string text) {
  for (std::size_t at = 0; (at = text.find("</", at)) != std::string::npos; at += 3) text.replace(at, 2, "<\\/");
  return text;
}

constexpr std::string_view kStyle = R"css(
html, body { margin: 0; height: 100%; overflow: hidden; background: #f4f4f2; font: 13px sans-serif; color: #222; }
canvas { position: absolute; left: 0; top: 0; display: block; }
#overlay { touch-action: none; }
.panel { position: absolute; background: rgba(255,255,255,0.85); padding: 4px 8px; border-radius: 4px; pointer-events: none; }
#header { left: 8px; top: 8px; }
#header h1 { font-size: 15px; margin: 0 0 2px 0; }
#source-label { left: 8px; bottom: 8px; }
#target-label { left: calc(50% + 8px); bottom: 8px; }
#toolbar { position: absolute; right: 8px; top: 8px; }
#toolbar button { font: 12px sans-serif; margin-left: 4px; }
#legend { right: 8px; top: 40px; display: none; }
#legend-bar { display: inline-block; width: 120px; height: 10px; vertical-align: middle; margin: 0 4px; }
#curve { right: 8px; bottom: 36px; display: none; background: rgba(255,255,255,0.7); }
)css";

}  // namespace

std::string escape_html(const std::string& text) {
  std::string out;
  for (char ch : text) {
    switch (ch) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}


Eigen::MatrixXd position_colours(const Mesh& mesh) {
  Eigen::MatrixXd colours = Eigen::MatrixXd::Constant(mesh.num_vertices(), 3, 0.5);
  if (mesh.num_vertices() == 0) return colours;
  const Eigen::RowVector3d lo = mesh.V.colwise().minCoeff(), hi = mesh.V.colwise().maxCoeff();
  const Eigen::RowVector3d centre = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
  for (int c = 0; c < 3; ++c)
    if (half(c) > 0) colours.col(c) = ((mesh.V.col(c).array() - centre(c)) / half(c) * 0.5 + 0.5).matrix();
  return colours;
}

Eigen::MatrixXd transfer_colours(const Mesh& target, const std::vector<int>& map,
                                 const Eigen::MatrixXd& source_colours) {
  check_map(target, map);
  if (source_colours.rows() != static_cast<Eigen::Index>(map.size()) || source_colours.cols() != 3)
    throw InvalidInputError(fmt::format("source colours are {} by {}, the map has {} entries",
                                        source_colours.rows(), source_colours.cols(), map.size()));
  const int n = target.num_vertices();
  Eigen::MatrixXd colours = Eigen::MatrixXd::Constant(n, 3, 0.5);
  std::vector<char> done(n, 0);
  std::vector<int> layer;
  for (std::size_t s = 0; s < map.size(); ++s) {
    const int t = map[s];
    if (t < 0 || done[t]) continue;
    colours.row(t) = source_colours.row(static_cast<Eigen::Index>(s));
    done[t] = 1;
    layer.push_back(t);
  }
  // Breadth-first layers: each vertex of the next layer averages its neighbours coloured before it.
  const EdgeGraph graph = build_edge_graph(target);
  std::vector<char> queued(done);
  while (!layer.empty()) {
    std::vector<int> next;
    for (int v : layer)
      for (int k = graph.offsets[v]; k < graph.offsets[v + 1]; ++k)
        if (const int w = graph.neighbors[k]; !queued[w]) {
          queued[w] = 1;
          next.push_back(w);
        }
    for (int w : next) {
      Eigen::RowVector3d sum = Eigen::RowVector3d::Zero();
      int count = 0;
      for (int k = graph.offsets[w]; k < graph.offsets[w + 1]; ++k)
        if (done[graph.neighbors[k]]) sum += colours.row(graph.neighbors[k]), ++count;
      if (count > 0) colours.row(w) = sum / count;
    }
    for (int w : next) done[w] = 1;
    layer = std::move(next);
  }
  return colours;
}

Eigen::MatrixXd source_colours_with_unmatched(const Mesh& source, const std::vector<int>& map) {
  Eigen::MatrixXd colours = position_colours(source);
  for (int s = 0; s < source.num_vertices(); ++s)
    if (static_cast<std::size_t>(s) >= map.size() || map[s] < 0) colours.row(s).setZero();
  return colours;
}

std::vector<double> target_vertex_errors(int target_vertices, const std::vector<std::pair<int, int>>& truth,
                                         const EvalResult& result) {
  if (result.errors.size() != truth.size())
    throw InvalidInputError(fmt::format("the evaluation has {} errors for {} truth lines", result.errors.size(),
                                        truth.size()));
  const double scale = result.target_area > 0 ? 1.0 / std::sqrt(result.target_area) : 1.0;
  std::vector<double> sum(target_vertices, 0.0);
  std::vector<int> measured(target_vertices, 0), named(target_vertices, 0);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const int j = truth[k].second;
    if (j < 0 || j >= target_vertices)
      throw InvalidInputError(fmt::format("truth line {}: target vertex {} is out of range", k + 1, j));
    ++named[j];
    const double e = result.errors[k];
    if (e >= 0 && std::isfinite(e)) sum[j] += e * scale, ++measured[j];
  }
  std::vector<double> errors(target_vertices, std::numeric_limits<double>::quiet_NaN());
  for (int j = 0; j < target_vertices; ++j)
    if (measured[j] > 0)
      errors[j] = sum[j] / measured[j];
    else if (named[j] > 0)
      errors[j] = std::numeric_limits<double>::infinity();
  return errors;
}

bool html_viewer_available() { return !detail::viewer_bundle().empty(); }

void require_html_viewer() {
  if (!html_viewer_available())
    throw Error("cannot write an HTML report: the viewer was not built (node and npm were not found when reodesic "
                "was built; install them, e.g. apt-get install nodejs npm, and rebuild)");
}

void write_html_report(const std::filesystem::path& path, const HtmlReportInput& input) {
  require_html_viewer();
  const std::string bundle = detail::viewer_bundle();
  if (!input.source || !input.target || !input.map)
    throw InvalidInputError("HTML report: source, target and map are required");
  const Mesh& source = *input.source;
  const Mesh& target = *input.target;
  const std::vector<int>& map = *input.map;
  check_map(target, map);
  for (const auto& [s, t] : input.robust)
    if (s < 0 || s >= source.num_vertices() || t < 0 || t >= target.num_vertices())
      throw InvalidInputError(fmt::format("HTML report: robust match ({}, {}) is out of range", s, t));
  const bool with_error = input.target_error && !input.target_error->empty();
  if (with_error && input.target_error->size() != static_cast<std::size_t>(target.num_vertices()))
    throw InvalidInputError(fmt::format("HTML report: {} target errors for {} target vertices",
                                        input.target_error->size(), target.num_vertices()));
  if (input.curve_thresholds.size() != input.curve_fractions.size())
    throw InvalidInputError("HTML report: the curve's thresholds and fractions differ in number");

  // The map may be longer than the source (a partial truth); colour what the source has.
  std::vector<int> source_map(map.begin(), map.begin() + std::min<std::size_t>(map.size(), source.num_vertices()));
  source_map.resize(source.num_vertices(), -1);
  const Eigen::MatrixXd source_colours = source_colours_with_unmatched(source, source_map);
  const Eigen::MatrixXd target_colours = transfer_colours(target, source_map, position_colours(source));

  nlohmann::json data;
  data["title"] = input.title;
  data["source"] = shape_json(source, source_colours);
  data["target"] = shape_json(target, target_colours);
  std::vector<std::int32_t> robust;
  for (const auto& [s, t] : input.robust) robust.push_back(s), robust.push_back(t);
  data["robust"] = base64(robust);
  if (with_error) {
    std::vector<float> error(input.target_error->begin(), input.target_error->end());
    data["target"]["error"] = base64(error);
    data["target"]["errorMax"] = input.curve_thresholds.empty() ? 0.25 : input.curve_thresholds.back();
  }
  if (!input.curve_thresholds.empty())
    data["curve"] = {{"thresholds", input.curve_thresholds}, {"fractions", input.curve_fractions}};

  const int unmatched = static_cast<int>(std::count(source_map.begin(), source_map.end(), -1));
  const std::string stats = fmt::format("{} source vertices ({} unmatched, black), {} target vertices, {} robust matches",
                                        source.num_vertices(), unmatched, target.num_vertices(), input.robust.size());
  const std::string title = input.title.empty() ? "reodesic map" : input.title;
  write_file_atomically(path, [&](std::ostream& out) {
    out << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" << escape_html(title)
        << "</title>\n<style>" << kStyle << "</style></head>\n<body>\n"
        << "<canvas id=\"view\"></canvas><canvas id=\"overlay\"></canvas>\n"
        << "<div class=\"panel\" id=\"header\"><h1>" << escape_html(title) << "</h1>" << escape_html(stats)
        << "<br>drag: orbit, wheel: zoom, right drag: pan (both views move together)</div>\n"
        << "<div class=\"panel\" id=\"source-label\">source: coloured by position (unmatched: black)</div>\n"
        << "<div class=\"panel\" id=\"target-label\">target: colours carried through the map</div>\n"
        << "<div id=\"toolbar\"><button data-key=\"e\">error map (e)</button><button data-key=\"l\">lines (l)</button>"
           "<button data-key=\"s\">spheres (s)</button><button data-key=\"r\">reset view (r)</button></div>\n"
        << "<div class=\"panel\" id=\"legend\">error / sqrt(area): 0<span id=\"legend-bar\"></span><span "
           "id=\"legend-max\"></span><br>magenta: unmatched or unreachable, grey: no truth line</div>\n"
        << "<div class=\"panel\" id=\"curve\"></div>\n"
        << "<script id=\"reodesic-data\" type=\"application/json\">" << escape_for_script(data.dump())
        << "</script>\n<script>" << escape_for_script(bundle) << "</script>\n</body></html>\n";
  });
}

void write_coloured_meshes(const std::filesystem::path& dir, const Mesh& source, const Mesh& target,
                           const std::vector<int>& map) {
  check_map(target, map);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw IOError(fmt::format("{}: cannot create folder: {}", dir.string(), ec.message()));
  std::vector<int> source_map(map.begin(), map.begin() + std::min<std::size_t>(map.size(), source.num_vertices()));
  source_map.resize(source.num_vertices(), -1);
  write_mesh(dir / "source.ply", source, source_colours_with_unmatched(source, source_map));
  write_mesh(dir / "target.ply", target, transfer_colours(target, source_map, position_colours(source)));
}

std::vector<std::pair<int, int>> robust_pairs(const MatchResult& result) {
  std::vector<std::pair<int, int>> pairs;
  const SparseMap& drawn = result.polished.map.empty() ? result.refined.robust : result.polished.map;
  for (const VertexMatch& m : drawn)
    if (m.source >= 0 && m.target >= 0) pairs.emplace_back(m.source, m.target);
  return pairs;
}

std::string write_demo_report(const std::filesystem::path& path, const Mesh& source, const Mesh& target,
                              const MatchResult& result, const std::vector<std::pair<int, int>>& truth,
                              const EvalResult& eval, const std::string& title) {
  const std::vector<double> errors = target_vertex_errors(target.num_vertices(), truth, eval);
  HtmlReportInput input;
  input.source = &source;
  input.target = &target;
  input.map = &result.map;
  input.robust = robust_pairs(result);
  input.target_error = &errors;
  input.curve_thresholds = eval.thresholds;
  input.curve_fractions = eval.fractions;
  input.title = title;
  write_html_report(path, input);
  return path.string();
}

}  // namespace reodesic
