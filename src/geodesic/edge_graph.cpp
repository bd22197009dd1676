// Compressed-row edge graph of a triangle mesh (the domain of Dijkstra, Section 4.2).
#include "reodesic/geodesic/edge_graph.h"

#include <algorithm>
#include <cstdint>
#include <numeric>

#include <boost/sort/spreadsort/integer_sort.hpp>

#include "reodesic/core/errors.h"

namespace reodesic {

double EdgeGraph::mean_edge_length() const {
  // Each undirected edge is stored twice with the same length, so the mean over the directed
  // entries equals the mean over undirected edges.
  if (lengths.empty()) return 0.0;
  return std::accumulate(lengths.begin(), lengths.end(), 0.0) / static_cast<double>(lengths.size());
}

EdgeGraph build_edge_graph(const Mesh& mesh) {
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw InvalidInputError("build_edge_graph: V and F must have 3 columns");
  const int n = mesh.num_vertices();
  if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n))
    throw InvalidInputError("build_edge_graph: face index out of range");

  // Directed half-edges (a, b) packed as one 64-bit key, sorted, deduplicated: the sorted order is
  // exactly the CSR order (by source, then by neighbour), and duplicates from shared or non-manifold
  // edges collapse to one. A radix sort (spreadsort): stage 0 builds the graph of each cut shape.
  std::vector<std::uint64_t> keys;
  keys.reserve(static_cast<std::size_t>(mesh.num_faces()) * 6);
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const auto a = static_cast<std::uint64_t>(mesh.F(f, c));
      const auto b = static_cast<std::uint64_t>(mesh.F(f, (c + 1) % 3));
      if (a == b) continue;  // a degenerate face with a repeated corner has no such edge
      keys.push_back((a << 32) | b);
      keys.push_back((b << 32) | a);
    }
  boost::sort::spreadsort::integer_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  EdgeGraph g;
  g.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  g.neighbors.resize(keys.size());
  g.lengths.resize(keys.size());
  for (std::size_t e = 0; e < keys.size(); ++e) {
    const int a = static_cast<int>(keys[e] >> 32);
    const int b = static_cast<int>(keys[e] & 0xffffffffu);
    ++g.offsets[static_cast<std::size_t>(a) + 1];
    g.neighbors[e] = b;
    g.lengths[e] = (mesh.V.row(a) - mesh.V.row(b)).norm();
  }
  std::partial_sum(g.offsets.begin(), g.offsets.end(), g.offsets.begin());
  if (!g.lengths.empty()) {
    const auto [lo, hi] = std::minmax_element(g.lengths.begin(), g.lengths.end());
    g.min_length = *lo;
    g.max_length = *hi;
  }
  // Breadth-first numbering, component by component from its least vertex; each vertex's neighbours
  // sorted by their new numbers, as in the graph itself.
  EdgeGraph::Renumbered& r = g.bfs;
  r.rank.assign(static_cast<std::size_t>(n), -1);
  r.order.reserve(static_cast<std::size_t>(n));
  for (int s = 0; s < n; ++s) {
    if (r.rank[static_cast<std::size_t>(s)] >= 0) continue;
    std::size_t head = r.order.size();
    r.rank[static_cast<std::size_t>(s)] = static_cast<int>(r.order.size());
    r.order.push_back(s);
    for (; head < r.order.size(); ++head) {
      const int u = r.order[head];
      for (int e = g.offsets[static_cast<std::size_t>(u)]; e < g.offsets[static_cast<std::size_t>(u) + 1]; ++e) {
        const int w = g.neighbors[static_cast<std::size_t>(e)];
        if (r.rank[static_cast<std::size_t>(w)] >= 0) continue;
        r.rank[static_cast<std::size_t>(w)] = static_cast<int>(r.order.size());
        r.order.push_back(w);
      }
    }
  }
  r.offsets.assign(1, 0);
  r.neighbors.reserve(g.neighbors.size());
  r.lengths.reserve(g.lengths.size());
  std::vector<std::pair<int, double>> around;
  for (const int u : r.order) {
    around.clear();
    for (int e = g.offsets[static_cast<std::size_t>(u)]; e < g.offsets[static_cast<std::size_t>(u) + 1]; ++e)
      around.push_back({r.rank[static_cast<std::size_t>(g.neighbors[static_cast<std::size_t>(e)])], g.lengths[static_cast<std::size_t>(e)]});
    std::sort(around.begin(), around.end());
    for (const auto& [w, length] : around) {
      r.neighbors.push_back(w);
      r.lengths.push_back(length);
    }
    r.offsets.push_back(static_cast<int>(r.neighbors.size()));
  }
  return g;
}

}  // namespace reodesic
