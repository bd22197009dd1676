// Farthest-point sampling (Eldar et al. 1997; Section 4.5) and AGD (Hilaga et al. 2001; Section 4.9).
#include "reodesic/sampling/farthest_point.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "reodesic/core/errors.h"

namespace reodesic {

namespace {

// argmax of key over vertices allowed by `ok`, finite keys only, ties to the lower index; -1 if none.
template <typename Ok>
int argmax_finite(const std::vector<double>& key, Ok ok) {
  int best = -1;
  for (int v = 0; v < static_cast<int>(key.size()); ++v)
    if (std::isfinite(key[v]) && ok(v) && (best < 0 || key[v] > key[best])) best = v;
  return best;
}

// AGD's strict total order on vertices: "u beats v" when its AGD is larger, or the same at a lower
// index (one maximum per plateau). Unreachable vertices beat none.
bool agd_beats(const Eigen::VectorXd& agd, int u, int v) {
  return std::isfinite(agd[u]) && (agd[u] > agd[v] || (agd[u] == agd[v] && u < v));
}

}  // namespace

GeodesicTable farthest_point_sampling(const EdgeGraph& graph, const SamplingOptions& options) {
  const int n = graph.num_vertices();
  if (options.num_samples < 1) throw InvalidInputError("farthest_point_sampling: num_samples must be >= 1");
  if (options.seed_vertex < 0 || options.seed_vertex >= n)
    throw InvalidInputError("farthest_point_sampling: seed vertex out of range");

  // The seed itself is not a sample: it only chooses the first one (the farthest vertex from it), so
  // that the first samples land on extremities whatever the seed.
  const std::vector<double> from_seed = dijkstra(graph, options.seed_vertex);
  int component = 0;
  for (double d : from_seed) component += std::isfinite(d);
  if (component < options.num_samples)
    throw InvalidInputError("farthest_point_sampling: the seed's component has " + std::to_string(component) +
                            " vertices, fewer than the " + std::to_string(options.num_samples) +
                            " samples asked for");

  std::vector<char> chosen(static_cast<std::size_t>(n), 0);
  auto not_chosen = [&](int v) { return !chosen[v]; };
  // The table is allocated once at its final size and filled row by row: growing it one row at a
  // time (append_source) copies the whole table each time, which at N = 50 on 12.5K vertices cost
  // as much as a third of the Dijkstra runs themselves.
  const int N = options.num_samples;
  GeodesicTable table;
  table.sources.reserve(static_cast<std::size_t>(N));
  table.dist.resize(N, n);
  table.pred.resize(N, n);
  // min over chosen samples of g(s, v): the quantity whose argmax is the next sample.
  std::vector<double> cover;
  std::vector<int> pred;
  std::vector<int> first;
  for (int v : options.first)
    if (v >= 0 && v < n && std::isfinite(from_seed[v]) && std::find(first.begin(), first.end(), v) == first.end())
      first.push_back(v);
  if (static_cast<int>(first.size()) > N) first.resize(static_cast<std::size_t>(N));
  int next = first.empty() ? argmax_finite(from_seed, not_chosen) : first[0];
  for (int k = 0; k < N; ++k) {
    chosen[next] = 1;
    table.sources.push_back(next);
    const std::vector<double> row = dijkstra(graph, next, {}, &pred);
    table.dist.row(k) = Eigen::Map<const Eigen::RowVectorXd>(row.data(), n);
    table.pred.row(k) = Eigen::Map<const Eigen::RowVectorXi>(pred.data(), n);
    if (k == 0)
      cover = row;
    else
      for (int v = 0; v < n; ++v) cover[v] = std::min(cover[v], row[v]);
    if (k + 1 < static_cast<int>(first.size())) next = first[static_cast<std::size_t>(k) + 1];
    else if (k + 1 < N) next = argmax_finite(cover, not_chosen);
  }
  return table;
}

Eigen::VectorXd agd_persistence(const EdgeGraph& graph, const Eigen::VectorXd& agd) {
  const int n = graph.num_vertices();
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(n));
  for (int v = 0; v < n; ++v)
    if (std::isfinite(agd[v])) order.push_back(v);
  std::sort(order.begin(), order.end(), [&](int u, int v) { return agd_beats(agd, u, v); });  // swept from the top
  std::vector<int> parent(static_cast<std::size_t>(n), -1);
  // Union-find; a root's own vertex is its component's maximum (components merge into the elder).
  auto find = [&](int v) {
    while (parent[static_cast<std::size_t>(v)] != v) {
      parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
      v = parent[static_cast<std::size_t>(v)];
    }
    return v;
  };
  Eigen::VectorXd persistence = Eigen::VectorXd::Zero(n);
  for (int v : order) {
    parent[static_cast<std::size_t>(v)] = v;
    for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
      const int u = graph.neighbors[static_cast<std::size_t>(e)];
      if (parent[static_cast<std::size_t>(u)] < 0) continue;  // not swept yet
      int a = find(u), b = find(v);
      if (a == b) continue;
      if (agd_beats(agd, b, a)) std::swap(a, b);  // a: the elder (the higher maximum)
      persistence[b] = agd[b] - agd[v];  // b's component ends here (0 when b is v itself: no maximum)
      parent[static_cast<std::size_t>(b)] = a;
    }
  }
  for (int v : order)
    if (find(v) == v) persistence[v] = std::numeric_limits<double>::infinity();
  return persistence;
}

BallFronts ball_fronts(const EdgeGraph& graph, int center, double radius, int min_size) {
  const std::vector<int> ball = geodesic_ball(graph, center, radius);
  const auto n = static_cast<std::size_t>(graph.num_vertices());
  // Per vertex: -2 in the ball, -1 outside and not reached yet, else the part of the outside it is in.
  std::vector<int> part(n, -1);
  for (int v : ball) part[static_cast<std::size_t>(v)] = -2;
  std::vector<int> front;
  std::vector<char> on_front(n, 0);
  for (int v : ball)
    for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e)
      if (const int w = graph.neighbors[static_cast<std::size_t>(e)]; part[static_cast<std::size_t>(w)] == -1 && !on_front[static_cast<std::size_t>(w)]) {
        on_front[static_cast<std::size_t>(w)] = 1;
        front.push_back(w);
      }
  // Flood fill from `start` through the vertices `step` admits, calling `visit` on each; returns how many.
  std::vector<int> stack;
  auto fill = [&](int start, auto&& step, auto&& visit) {
    int size = 0;
    stack.assign(1, start);
    visit(start);
    while (!stack.empty()) {
      const int u = stack.back();
      stack.pop_back();
      ++size;
      for (int e = graph.offsets[static_cast<std::size_t>(u)]; e < graph.offsets[static_cast<std::size_t>(u) + 1]; ++e)
        if (const int w = graph.neighbors[static_cast<std::size_t>(e)]; step(w)) {
          visit(w);
          stack.push_back(w);
        }
    }
    return size;
  };
  // The parts of the outside (only those the fronts touch are filled).
  int parts = 0;
  for (int start : front)
    if (part[static_cast<std::size_t>(start)] == -1) {
      const int label = parts++;
      fill(start, [&](int w) { return part[static_cast<std::size_t>(w)] == -1; }, [&](int w) { part[static_cast<std::size_t>(w)] = label; });
    }
  // The fronts: components of the front vertices along edges between them.
  BallFronts out;
  std::vector<char> seen(n, 0), part_has_front(static_cast<std::size_t>(parts), 0);
  for (int start : front) {
    if (seen[static_cast<std::size_t>(start)]) continue;
    const int size = fill(start, [&](int w) { return on_front[static_cast<std::size_t>(w)] && !seen[static_cast<std::size_t>(w)]; },
                          [&](int w) { seen[static_cast<std::size_t>(w)] = 1; });
    if (size < min_size) continue;
    ++out.fronts;
    if (!part_has_front[static_cast<std::size_t>(part[static_cast<std::size_t>(start)])]) {
      part_has_front[static_cast<std::size_t>(part[static_cast<std::size_t>(start)])] = 1;
      ++out.outside_parts;
    }
  }
  return out;
}

std::vector<int> agd_extremities(const EdgeGraph& graph, const Eigen::VectorXd& agd, int count, double radius,
                                 bool by_persistence, double tip_radius) {
  const int n = graph.num_vertices();
  // Vertices of a tube passed over (tip_radius): they neither are maxima nor beat any vertex, so a
  // tip that the tube's middle outranked within `radius` (a hand next to a tunnel's mouth) can be a
  // maximum again.
  std::vector<char> tube(static_cast<std::size_t>(n), 0);
  auto beats = [&](int u, int v) { return !tube[static_cast<std::size_t>(u)] && agd_beats(agd, u, v); };
  std::optional<Eigen::VectorXd> persistence;
  if (by_persistence) persistence = agd_persistence(graph, agd);
  // A tube's middle passed over, the next vertices along it are maxima in turn: each round passes over
  // a ball of tip_radius more, up to this many rounds (then the remaining ones are only skipped).
  constexpr int kTubeRounds = 32;
  // Whether a maximum has a handle through its ball does not depend on the tubes passed over: each
  // maximum is asked once, however many rounds it survives.
  std::map<int, bool> on_tube;
  auto tube_middle = [&](int v) {
    auto [it, fresh] = on_tube.try_emplace(v, false);
    if (fresh) it->second = ball_fronts(graph, v, tip_radius).handles() > 0;
    return it->second;
  };
  for (int round = 0;; ++round) {
    std::vector<std::pair<double, int>> maxima;
    for (int v = 0; v < n; ++v) {
      if (!std::isfinite(agd[v]) || tube[static_cast<std::size_t>(v)]) continue;
      bool peak = true;  // the one-ring first: it rules out nearly every vertex before any ball is grown
      for (int e = graph.offsets[static_cast<std::size_t>(v)]; peak && e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e)
        peak = !beats(graph.neighbors[static_cast<std::size_t>(e)], v);
      if (!peak) continue;
      for (int u : geodesic_ball(graph, v, radius))
        if (beats(u, v)) {
          peak = false;
          break;
        }
      if (peak) maxima.emplace_back(-agd[v], v);
    }
    std::sort(maxima.begin(), maxima.end());  // descending AGD, ties to the lower index
    if (persistence)
      std::stable_sort(maxima.begin(), maxima.end(), [&](const auto& a, const auto& b) { return (*persistence)[a.second] > (*persistence)[b.second]; });
    std::vector<int> out;
    bool passed_over = false;
    for (std::size_t i = 0; i < maxima.size() && static_cast<int>(out.size()) < count; ++i) {
      const int v = maxima[i].second;
      if (tip_radius > 0 && tube_middle(v)) {
        if (round < kTubeRounds) {
          for (int u : geodesic_ball(graph, v, tip_radius)) tube[static_cast<std::size_t>(u)] = 1;
          passed_over = true;
        }
        continue;
      }
      out.push_back(v);
    }
    if (!passed_over) return out;
  }
}

Eigen::VectorXd average_geodesic_distance(const GeodesicTable& table) {
  const auto n = table.dist.cols();
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
  Eigen::VectorXi count = Eigen::VectorXi::Zero(n);
  // Row by row (the table is row-major); unreachable entries are skipped, not averaged in.
  for (int r = 0; r < table.num_sources(); ++r)
    for (Eigen::Index v = 0; v < n; ++v)
      if (std::isfinite(table.dist(r, v))) {
        sum[v] += table.dist(r, v);
        ++count[v];
      }
  Eigen::VectorXd agd(n);
  for (Eigen::Index v = 0; v < n; ++v) agd[v] = count[v] > 0 ? sum[v] / count[v] : kUnreachable;
  return agd;
}

}  // namespace reodesic
