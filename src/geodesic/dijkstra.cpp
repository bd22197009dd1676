// Dijkstra geodesics on the edge graph (Section 4.2), the per-sample table and the barycentric
// estimate of Eqs. (12)-(13).
#include "reodesic/geodesic/dijkstra.h"

#include <boost/heap/d_ary_heap.hpp>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "reodesic/core/errors.h"

namespace reodesic {

namespace {

// The frontier of every Dijkstra run: (distance, vertex), least first, ties by vertex index. A 4-ary heap
// (shallower than std::priority_queue's binary one): 9.7 -> 8.4 ms a full run on a 60K-vertex KIDS mesh.
// The pop order is the same total order, so distances, predecessor trees and balls are unchanged.
using Frontier = std::pair<double, int>;
using FrontierHeap =
    boost::heap::d_ary_heap<Frontier, boost::heap::arity<4>, boost::heap::compare<std::greater<Frontier>>>;

void check_vertex(const EdgeGraph& graph, int v, const char* what) {
  if (v < 0 || v >= graph.num_vertices())
    throw InvalidInputError(std::string(what) + ": vertex " + std::to_string(v) + " out of range");
}

// Single-source Dijkstra writing into caller-owned rows (so the table's rows are filled in place).
// Binary heap with lazy deletion: a vertex may be pushed more than once; stale entries are skipped
// when popped. Ties in the heap break by vertex index, so the predecessor tree is deterministic.
void dijkstra_into(const EdgeGraph& graph, int source, std::span<const int> stop_after, double* dist,
                   int* pred) {
  const int n = graph.num_vertices();
  std::fill(dist, dist + n, kUnreachable);
  std::fill(pred, pred + n, -1);
  std::vector<char> settled(static_cast<std::size_t>(n), 0);

  // Vertices that must be settled before an early stop (duplicates counted once).
  std::vector<char> wanted;
  int remaining = 0;
  if (!stop_after.empty()) {
    wanted.assign(static_cast<std::size_t>(n), 0);
    for (int v : stop_after)
      if (!wanted[v]) {
        wanted[v] = 1;
        ++remaining;
      }
  }

  FrontierHeap heap;
  dist[source] = 0.0;
  heap.push({0.0, source});
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (settled[u]) continue;
    settled[u] = 1;
    if (!wanted.empty() && wanted[u] && --remaining == 0) break;
    for (int e = graph.offsets[u]; e < graph.offsets[u + 1]; ++e) {
      const int w = graph.neighbors[e];
      const double nd = d + graph.lengths[e];
      if (nd < dist[w]) {
        dist[w] = nd;
        pred[w] = u;
        heap.push({nd, w});
      }
    }
  }
  if (!wanted.empty()) {
    // After an early stop only settled distances are final; the rest are reported as unreached.
    for (int v = 0; v < n; ++v)
      if (!settled[v]) {
        dist[v] = kUnreachable;
        pred[v] = -1;
      }
  }
}

// The ring of bucket_distances' queue for `graph`: its size (0 where the heap serves better), a power
// of two so that a bucket's slot is its index masked (a 64-bit division per relaxation cost a fifth
// of a full run: 0.72 -> 0.58 ms on a 12.5K-vertex SCAPE mesh), and 1 / bucket width.
struct Ring {
  std::size_t size = 0;
  double inv = 0;
  std::size_t slot(std::size_t bucket) const { return bucket & (size - 1); }
};
Ring bucket_ring(const EdgeGraph& graph) {
  if (!(graph.min_length > 0) || !(graph.max_length >= graph.min_length)) return {};
  const double inv = 1.0 / (0.999 * graph.min_length);  // the margin outweighs rounding
  const double span = std::ceil(graph.max_length * inv) + 2;
  if (!(span <= 4.0 * graph.num_vertices() + 1024)) return {};
  std::size_t size = 1;
  while (static_cast<double>(size) < span) size <<= 1;  // at most twice the span
  return {size, inv};
}

// Distances alone (no predecessor tree, no early stop) by a bucket queue: Dial's algorithm for real
// lengths. Bucket b holds the vertices whose tentative distance lies in [b w, (b + 1) w), w just under
// the shortest edge, so every vertex in the lowest non-empty bucket is final (a shorter path to it would
// pass a vertex at least one shortest edge nearer, in an earlier bucket, settled and relaxed already)
// and a bucket is settled in any order, without a heap. Every tentative distance lies within the
// longest edge of the current bucket, so a ring of ceil(longest / w) + 2 buckets holds them all. The
// distances are the heap's bit for bit: each is the least of the same sums. Ties settle in another
// order, though, so predecessor trees and early stops keep the heap. A full run on a 12.5K-vertex SCAPE
// mesh: 1.60 -> 0.88 ms; a 60K-vertex KIDS mesh: 8.9 -> 6.7 ms (NOTES.md section 43).
// Returns false (and leaves `dist` to the heap) when the ring would be too large for the graph (an
// edge of zero length, or lengths that differ by more than about #V times), or when the run passes
// more than 16 #V + 4096 buckets, mostly empty (a sliver edge far shorter than the rest): beyond that
// the heap is the cheaper queue.
bool bucket_distances(const EdgeGraph& graph, int source, double* dist) {
  const int n = graph.num_vertices();
  const Ring queue = bucket_ring(graph);
  const auto [ring, inv] = queue;
  if (ring == 0) return false;
  thread_local std::vector<std::vector<int>> buckets;
  thread_local std::vector<char> settled;
  if (buckets.size() < ring) buckets.resize(ring);
  settled.assign(static_cast<std::size_t>(n), 0);
  // On the breadth-first renumbering where the graph has one (EdgeGraph::bfs), into a buffer that is
  // scattered back to `dist` at the end.
  const EdgeGraph::Renumbered& bfs = graph.bfs;
  const bool renumbered = bfs.order.size() == static_cast<std::size_t>(n) && bfs.offsets.size() == static_cast<std::size_t>(n) + 1;
  thread_local std::vector<double> local;
  double* const out = dist;
  if (renumbered) {
    local.resize(static_cast<std::size_t>(n));
    dist = local.data();
    source = bfs.rank[static_cast<std::size_t>(source)];
  }
  std::fill(dist, dist + n, kUnreachable);
  std::size_t pending = 1;  // entries in the ring, stale ones included
  const std::size_t most_buckets = 16 * static_cast<std::size_t>(n) + 4096;
  dist[source] = 0.0;
  buckets[0].push_back(source);
  // The graph's arrays through local pointers: the stores into `dist` and the buckets could alias the
  // vectors' members, which the compiler would otherwise reload at every edge (0.72 -> 0.59 ms a run
  // on SCAPE, with the masked slot).
  const int* const offsets = renumbered ? bfs.offsets.data() : graph.offsets.data();
  const int* const neighbors = renumbered ? bfs.neighbors.data() : graph.neighbors.data();
  const double* const lengths = renumbered ? bfs.lengths.data() : graph.lengths.data();
  for (std::size_t b = 0; pending > 0; ++b) {
    if (b > most_buckets) {
      for (std::size_t k = 0; k < ring; ++k) buckets[k].clear();  // the next run starts empty
      return false;
    }
    std::vector<int>& here = buckets[queue.slot(b)];
    // Relaxing from this bucket only fills later ones (every edge is longer than w), so `here` does
    // not grow while it is read.
    for (const int u : here) {
      if (settled[static_cast<std::size_t>(u)]) continue;
      settled[static_cast<std::size_t>(u)] = 1;
      const double d = dist[u];
      for (int e = offsets[u]; e < offsets[u + 1]; ++e) {
        const int w = neighbors[e];
        const double nd = d + lengths[e];
        if (nd < dist[w]) {
          dist[w] = nd;
          buckets[queue.slot(static_cast<std::size_t>(nd * inv))].push_back(w);
          ++pending;
        }
      }
    }
    pending -= here.size();
    here.clear();
  }
  if (renumbered)
    for (int k = 0; k < n; ++k) out[bfs.order[static_cast<std::size_t>(k)]] = local[static_cast<std::size_t>(k)];
  return true;
}

}  // namespace

std::vector<double> dijkstra(const EdgeGraph& graph, int source, std::span<const int> stop_after,
                             std::vector<int>* predecessor) {
  check_vertex(graph, source, "dijkstra");
  for (int v : stop_after) check_vertex(graph, v, "dijkstra (stop_after)");
  const auto n = static_cast<std::size_t>(graph.num_vertices());
  std::vector<double> dist(n);
  if (stop_after.empty() && !predecessor && bucket_distances(graph, source, dist.data())) return dist;
  std::vector<int> local;
  std::vector<int>& pred = predecessor ? *predecessor : local;
  pred.resize(n);
  dijkstra_into(graph, source, stop_after, dist.data(), pred.data());
  return dist;
}

std::vector<int> GeodesicTable::path(int row, int v) const {
  if (row < 0 || row >= num_sources()) throw InvalidInputError("GeodesicTable::path: row out of range");
  if (v < 0 || v >= dist.cols()) throw InvalidInputError("GeodesicTable::path: vertex out of range");
  std::vector<int> chain;
  if (!std::isfinite(dist(row, v))) return chain;
  // Walk the predecessor tree back to the source; a tree path has at most #V vertices.
  for (int u = v; u != -1 && static_cast<Eigen::Index>(chain.size()) <= dist.cols(); u = pred(row, u))
    chain.push_back(u);
  std::reverse(chain.begin(), chain.end());
  return chain;
}

std::vector<double> dijkstra_from_set(const EdgeGraph& graph, std::span<const int> sources, std::vector<int>* nearest) {
  const auto n = static_cast<std::size_t>(graph.num_vertices());
  std::vector<double> d(n, kUnreachable);
  std::vector<int> from(n, -1);
  FrontierHeap heap;
  for (int v : sources) {
    check_vertex(graph, v, "dijkstra_from_set");
    if (d[static_cast<std::size_t>(v)] == 0) continue;
    d[static_cast<std::size_t>(v)] = 0;
    from[static_cast<std::size_t>(v)] = v;
    heap.push({0.0, v});
  }
  while (!heap.empty()) {
    const auto [du, u] = heap.top();
    heap.pop();
    if (du > d[static_cast<std::size_t>(u)]) continue;
    for (int e = graph.offsets[static_cast<std::size_t>(u)]; e < graph.offsets[static_cast<std::size_t>(u) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      const double dw = du + graph.lengths[static_cast<std::size_t>(e)];
      if (dw < d[static_cast<std::size_t>(w)]) {
        d[static_cast<std::size_t>(w)] = dw;
        from[static_cast<std::size_t>(w)] = from[static_cast<std::size_t>(u)];
        heap.push({dw, w});
      }
    }
  }
  if (nearest) *nearest = std::move(from);
  return d;
}

std::vector<int> geodesic_ball(const EdgeGraph& graph, int center, double radius) {
  // One distance array per thread, reset after each call through the vertices it touched: a ball
  // costs its own size, not #V (the dense refinement asks for one per vertex).
  thread_local std::vector<double> dist;
  if (dist.size() < static_cast<std::size_t>(graph.num_vertices()))
    dist.assign(static_cast<std::size_t>(graph.num_vertices()), kUnreachable);
  std::vector<int> ball;
  dist[static_cast<std::size_t>(center)] = 0.0;
  ball.push_back(center);
  // The set of vertices within `radius` does not depend on the order they settle in, so the bucket
  // queue of bucket_distances serves here too (a vertex whose entry is in a later bucket than its
  // distance's is stale and skipped); the heap where its ring would be too large.
  const Ring queue = bucket_ring(graph);
  const auto [ring, inv] = queue;
  auto relax = [&](int v, double d, auto&& push) {
    for (int e = graph.offsets[static_cast<std::size_t>(v)]; e < graph.offsets[static_cast<std::size_t>(v) + 1]; ++e) {
      const int w = graph.neighbors[static_cast<std::size_t>(e)];
      const double nd = d + graph.lengths[static_cast<std::size_t>(e)];
      if (nd > radius || nd >= dist[static_cast<std::size_t>(w)]) continue;
      if (dist[static_cast<std::size_t>(w)] == kUnreachable) ball.push_back(w);
      dist[static_cast<std::size_t>(w)] = nd;
      push(w, nd);
    }
  };
  // A ball costs its own size on the heap; on the ring it passes radius / width buckets, so the ring
  // only where those are few.
  if (ring > 0 && radius * inv <= 65536) {
    thread_local std::vector<std::vector<int>> buckets;
    if (buckets.size() < ring) buckets.resize(ring);
    std::size_t pending = 1;
    buckets[0].push_back(center);
    for (std::size_t b = 0; pending > 0; ++b) {
      std::vector<int>& here = buckets[queue.slot(b)];
      for (const int v : here) {
        const double d = dist[static_cast<std::size_t>(v)];
        if (static_cast<std::size_t>(d * inv) != b) continue;  // stale: v moved to an earlier bucket
        relax(v, d, [&](int w, double nd) {
          buckets[queue.slot(static_cast<std::size_t>(nd * inv))].push_back(w);
          ++pending;
        });
      }
      pending -= here.size();
      here.clear();
    }
  } else {
    FrontierHeap heap;
    heap.push({0.0, center});
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      if (d > dist[static_cast<std::size_t>(v)]) continue;
      relax(v, d, [&](int w, double nd) { heap.push({nd, w}); });
    }
  }
  for (int v : ball) dist[static_cast<std::size_t>(v)] = kUnreachable;
  std::sort(ball.begin(), ball.end());
  return ball;
}

GeodesicTable geodesic_table(const EdgeGraph& graph, std::span<const int> sources) {
  for (int s : sources) check_vertex(graph, s, "geodesic_table");
  GeodesicTable table;
  table.sources.assign(sources.begin(), sources.end());
  const int n = graph.num_vertices();
  const int N = table.num_sources();
  table.dist.resize(N, n);
  table.pred.resize(N, n);
  // One task per row: each row is written by exactly one task, so the table does not depend on the
  // thread count or scheduling.
  tbb::parallel_for(0, N, [&](int r) {
    dijkstra_into(graph, table.sources[r], {}, table.dist.row(r).data(), table.pred.row(r).data());
  });
  return table;
}

void append_source(GeodesicTable& table, const EdgeGraph& graph, int source) {
  check_vertex(graph, source, "append_source");
  const int n = graph.num_vertices();
  if (table.num_sources() > 0 && table.dist.cols() != n)
    throw InvalidInputError("append_source: table was built on a different graph");
  const int r = table.num_sources();
  table.sources.push_back(source);
  // Row-major storage: growing by one row keeps the existing rows where they are.
  table.dist.conservativeResize(r + 1, n);
  table.pred.conservativeResize(r + 1, n);
  dijkstra_into(graph, source, {}, table.dist.row(r).data(), table.pred.row(r).data());
}

double sampling_radius(const GeodesicTable& table) {
  const int N = table.num_sources();
  double sum = 0.0;
  int count = 0;
  for (int r = 0; r < N; ++r) {
    double nearest = kUnreachable;
    for (int q = 0; q < N; ++q)
      if (q != r && table.sources[q] != table.sources[r])
        nearest = std::min(nearest, table.dist(r, table.sources[q]));
    if (std::isfinite(nearest)) {
      sum += nearest;
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

BarycentricGeodesic::BarycentricGeodesic(const GeodesicTable& table) : table_(&table) {
  const int N = table.num_sources();
  const auto n = table.dist.cols();

  sigma_ = sampling_radius(table);
  // Degenerate sampling (one sample, or all in separate components): any positive scale keeps the
  // weights defined; with at most one reaching representative per vertex they do not matter anyway.
  if (!(sigma_ > 0.0) || !std::isfinite(sigma_)) sigma_ = 1.0;

  rep_.setConstant(n, 3, -1);
  weight_.setZero(n, 3);
  for (Eigen::Index v = 0; v < n; ++v) {
    // The three nearest samples by g(r, v): the column v of the table (ties to the lower row).
    int best[3] = {-1, -1, -1};
    double bd[3] = {kUnreachable, kUnreachable, kUnreachable};
    for (int r = 0; r < N; ++r) {
      const double d = table.dist(r, v);
      if (!(d < bd[2])) continue;
      int k = 2;
      while (k > 0 && d < bd[k - 1]) {
        bd[k] = bd[k - 1];
        best[k] = best[k - 1];
        --k;
      }
      bd[k] = d;
      best[k] = r;
    }
    // Eq. (12): exp(-g / sigma), normalised to sum to 1. Factoring out exp(-g_min / sigma) first
    // avoids underflow to 0/0 for vertices far from every sample.
    double total = 0.0;
    double w[3] = {0.0, 0.0, 0.0};
    for (int k = 0; k < 3; ++k)
      if (best[k] >= 0) {
        w[k] = std::exp(-(bd[k] - bd[0]) / sigma_);
        total += w[k];
      }
    for (int k = 0; k < 3; ++k) {
      rep_(v, k) = best[k];
      weight_(v, k) = total > 0.0 ? w[k] / total : 0.0;
    }
  }
}

double BarycentricGeodesic::operator()(int v, int v_prime) const {
  const auto n = table_->dist.cols();
  if (v < 0 || v >= n || v_prime < 0 || v_prime >= n)
    throw InvalidInputError("BarycentricGeodesic: vertex out of range");
  // Eq. (13): g(v, v') = sum_i w_i(v) g(r_i, v'). A representative that does not reach v' (another
  // component) is left out and the remaining weights renormalised, rather than forming 0 * inf.
  double sum = 0.0, wsum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const int r = rep_(v, k);
    if (r < 0) continue;
    const double d = table_->dist(r, v_prime);
    if (!std::isfinite(d)) continue;
    sum += weight_(v, k) * d;
    wsum += weight_(v, k);
  }
  return wsum > 0.0 ? sum / wsum : kUnreachable;
}

}  // namespace reodesic
