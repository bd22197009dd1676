#include "reodesic/eval/evaluate.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string_view>

#include <fmt/core.h>
#include <fmt/ostream.h>
#include <tbb/parallel_for.h>

#include "reodesic/core/errors.h"
#include "reodesic/geometry/weld.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/io/atomic_file.h"

namespace reodesic {
namespace {

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IOError(fmt::format("{}: cannot open file", path.string()));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw IOError(fmt::format("{}: read failed", path.string()));
  return buffer.str();
}

// The file's lines without their "\n" / "\r\n"; trailing empty (or blank) lines are dropped, any other
// blank line is an error because it would shift the line-to-index correspondence.
std::vector<std::string_view> split_lines(std::string_view text, const std::filesystem::path& path) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(start, end - start);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    lines.push_back(line);
    start = end + 1;
  }
  auto blank = [](std::string_view s) { return s.find_first_not_of(" \t") == std::string_view::npos; };
  while (!lines.empty() && blank(lines.back())) lines.pop_back();
  if (lines.empty()) throw InvalidInputError(fmt::format("{}: the file has no lines", path.string()));
  for (std::size_t k = 0; k < lines.size(); ++k)
    if (blank(lines[k]))
      throw InvalidInputError(fmt::format("{}:{}: empty line (only allowed at the end)", path.string(), k + 1));
  return lines;
}

std::vector<std::string_view> split_tokens(std::string_view line) {
  std::vector<std::string_view> tokens;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) tokens.push_back(line.substr(i, j - i));
    i = j;
  }
  return tokens;
}

bool parse_int(std::string_view token, int& value) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && ptr == token.data() + token.size();
}

std::string quoted(std::string_view line) {
  constexpr std::size_t kMax = 40;
  if (line.size() <= kMax) return fmt::format("'{}'", line);
  return fmt::format("'{}...'", line.substr(0, kMax));
}

}  // namespace

std::vector<int> read_map(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  const auto lines = split_lines(text, path);
  std::vector<int> map(lines.size());
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto tokens = split_tokens(lines[k]);
    int value = 0;
    if (tokens.size() != 1 || !parse_int(tokens[0], value))
      throw InvalidInputError(fmt::format("{}:{}: expected one integer (a target vertex or -1), got {}",
                                          path.string(), k + 1, quoted(lines[k])));
    if (value < -1)
      throw InvalidInputError(fmt::format("{}:{}: target vertex {} is negative (only -1, unmatched, is allowed)",
                                          path.string(), k + 1, value));
    map[k] = value;
  }
  return map;
}

void write_map(const std::filesystem::path& path, const std::vector<int>& map) {
  write_file_atomically(path, [&](std::ostream& out) {
    for (int v : map) fmt::print(out, "{}\n", v);
  });
}

std::vector<std::pair<int, int>> read_truth(const std::filesystem::path& path) {
  const std::string text = read_text(path);
  const auto lines = split_lines(text, path);
  std::vector<std::pair<int, int>> truth(lines.size());
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const auto tokens = split_tokens(lines[k]);
    int i = 0, j = 0;
    if (tokens.size() != 2 || !parse_int(tokens[0], i) || !parse_int(tokens[1], j))
      throw InvalidInputError(fmt::format("{}:{}: expected two integers \"i j\" (source vertex, target vertex), got {}",
                                          path.string(), k + 1, quoted(lines[k])));
    if (i < 0 || j < 0)
      throw InvalidInputError(fmt::format("{}:{}: negative vertex index in {}", path.string(), k + 1, quoted(lines[k])));
    truth[k] = {i, j};
  }
  return truth;
}

EvalResult evaluate_map(const Mesh& target, const std::vector<int>& map,
                        const std::vector<std::pair<int, int>>& truth, const EvalOptions& options) {
  if (options.curve_steps < 2 || !(options.curve_max > 0) || !std::isfinite(options.curve_max))
    throw InvalidInputError(fmt::format("evaluation curve needs at least 2 steps and a positive maximum (got {} steps, max {})",
                                        options.curve_steps, options.curve_max));
  if (truth.empty()) throw InvalidInputError(fmt::format("{}: the truth has no lines", options.truth_name));
  const int nv = target.num_vertices();
  const int map_size = static_cast<int>(map.size());
  for (int k = 0; k < map_size; ++k)
    if (map[k] < -1 || map[k] >= nv)
      throw InvalidInputError(fmt::format("{}:{}: target vertex {} is out of range (the target has {} vertices)",
                                          options.map_name, k + 1, map[k], nv));
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const auto [i, j] = truth[k];
    if (i < 0 || i >= map_size)
      throw InvalidInputError(fmt::format("{}:{}: source vertex {} is beyond the map {} ({} lines, source vertices 0..{})",
                                          options.truth_name, k + 1, i, options.map_name, map_size, map_size - 1));
    if (j < 0 || j >= nv)
      throw InvalidInputError(fmt::format("{}:{}: target vertex {} is out of range (the target has {} vertices)",
                                          options.truth_name, k + 1, j, nv));
  }

  // Geodesics on the welded target: a seam's copies are one point (weld.h), and the seam no cut.
  const WeldedMesh welded = weld_coincident(target);
  const EdgeGraph graph = build_edge_graph(welded.merged ? welded.mesh : target);
  auto node = [&](int v) { return welded.merged ? welded.to_welded[static_cast<std::size_t>(v)] : v; };
  EvalResult result;
  result.target_mean_edge_length = graph.mean_edge_length();
  result.target_area = surface_area(target);
  if (!(result.target_mean_edge_length > 0) || !std::isfinite(result.target_mean_edge_length))
    throw InvalidInputError("target mesh has no edges of positive length: D_grd (Eq. 14) is undefined");
  if (!(result.target_area > 0) || !std::isfinite(result.target_area))
    throw InvalidInputError("target mesh has zero area: the error-fraction curve is undefined");

  // Group truth lines by predicted vertex: one early-stopping Dijkstra per distinct prediction.
  const int lines = static_cast<int>(truth.size());
  result.truth_lines = lines;
  result.errors.assign(lines, -1.0);
  std::vector<int> order;  // matched lines sorted by prediction, then line number
  order.reserve(lines);
  for (int k = 0; k < lines; ++k)
    if (map[truth[k].first] >= 0) order.push_back(k);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return map[truth[a].first] < map[truth[b].first]; });
  std::vector<int> group_start;  // runs of equal prediction inside `order`
  for (int r = 0; r < static_cast<int>(order.size()); ++r)
    if (r == 0 || map[truth[order[r]].first] != map[truth[order[r - 1]].first]) group_start.push_back(r);
  group_start.push_back(static_cast<int>(order.size()));

  const int groups = static_cast<int>(group_start.size()) - 1;
  tbb::parallel_for(0, groups, [&](int g) {
    const int begin = group_start[g], end = group_start[g + 1];
    const int predicted = node(map[truth[order[begin]].first]);
    std::vector<int> wanted;
    wanted.reserve(end - begin);
    for (int r = begin; r < end; ++r) wanted.push_back(node(truth[order[r]].second));
    std::sort(wanted.begin(), wanted.end());
    wanted.erase(std::unique(wanted.begin(), wanted.end()), wanted.end());
    // A prediction that is its own truth needs no search.
    if (wanted.size() == 1 && wanted[0] == predicted) {
      for (int r = begin; r < end; ++r) result.errors[order[r]] = 0.0;
      return;
    }
    const std::vector<double> dist = dijkstra(graph, predicted, wanted);
    for (int r = begin; r < end; ++r) result.errors[order[r]] = dist[node(truth[order[r]].second)];
  });

  // Sums in line order: the result does not depend on the thread count.
  double sum = 0;
  for (int k = 0; k < lines; ++k) {
    const double e = result.errors[k];
    if (e < 0) continue;
    ++result.matched_lines;
    if (std::isfinite(e)) {
      sum += e;
      ++result.measured_lines;
    } else {
      result.errors[k] = std::numeric_limits<double>::infinity();
      ++result.unreachable_lines;
    }
  }
  const double sqrt_area = std::sqrt(result.target_area);
  result.unmatched_share = static_cast<double>(lines - result.matched_lines) / lines;
  result.unreachable_share = static_cast<double>(result.unreachable_lines) / lines;
  if (result.measured_lines > 0) {
    result.mean_error = sum / result.measured_lines;
    result.d_grd = result.mean_error / result.target_mean_edge_length;
    result.d_area = result.mean_error / sqrt_area;
  }

  // Error-fraction curve (Kim et al. 2011): share of all truth lines with error / sqrt(area) <= t.
  std::vector<double> normalized;
  normalized.reserve(result.measured_lines);
  for (double e : result.errors)
    if (e >= 0 && std::isfinite(e)) normalized.push_back(e / sqrt_area);
  std::sort(normalized.begin(), normalized.end());
  const int steps = options.curve_steps;
  result.thresholds.resize(steps);
  result.fractions.resize(steps);
  for (int s = 0; s < steps; ++s) {
    const double t = options.curve_max * s / (steps - 1);
    const auto within = std::upper_bound(normalized.begin(), normalized.end(), t) - normalized.begin();
    result.thresholds[s] = t;
    result.fractions[s] = static_cast<double>(within) / lines;
  }
  return result;
}

nlohmann::json to_json(const EvalResult& result, bool with_curve) {
  const bool measured = result.measured_lines > 0;
  nlohmann::json j;
  j["d_grd"] = measured ? nlohmann::json(result.d_grd) : nlohmann::json(nullptr);
  j["d_area"] = measured ? nlohmann::json(result.d_area) : nlohmann::json(nullptr);
  j["mean_error"] = measured ? nlohmann::json(result.mean_error) : nlohmann::json(nullptr);
  j["unmatched_share"] = result.unmatched_share;
  j["unreachable_share"] = result.unreachable_share;
  j["truth_lines"] = result.truth_lines;
  j["matched_lines"] = result.matched_lines;
  j["unreachable_lines"] = result.unreachable_lines;
  j["measured_lines"] = result.measured_lines;
  j["target_mean_edge_length"] = result.target_mean_edge_length;
  j["target_area"] = result.target_area;
  if (with_curve) {
    nlohmann::json curve = nlohmann::json::array();
    for (std::size_t s = 0; s < result.thresholds.size(); ++s)
      curve.push_back({{"threshold", result.thresholds[s]}, {"fraction", result.fractions[s]}});
    j["curve"] = std::move(curve);
  }
  return j;
}

void write_curve_csv(const std::filesystem::path& path, const EvalResult& result) {
  write_file_atomically(path, [&](std::ostream& out) {
    fmt::print(out, "threshold,fraction\n");
    for (std::size_t s = 0; s < result.thresholds.size(); ++s)
      fmt::print(out, "{},{}\n", result.thresholds[s], result.fractions[s]);
  });
}

}  // namespace reodesic
