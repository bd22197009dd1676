// Edge graph and Dijkstra geodesics (Section 4.2), the geodesic table and the barycentric estimate of
// Eqs. (12)-(13).
#include "reodesic/geodesic/dijkstra.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/core/parallel.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/sampling/farthest_point.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

bool adjacent(const EdgeGraph& g, int a, int b, double* length = nullptr) {
  for (int e = g.offsets[a]; e < g.offsets[a + 1]; ++e)
    if (g.neighbors[e] == b) {
      if (length) *length = g.lengths[e];
      return true;
    }
  return false;
}

// Exact edge-graph distance on grid(): vertices with i + j even have all eight neighbours, the others
// only the four axis ones. Any path can be reordered (the moves commute), so the octile distance
// max + (sqrt2 - 1) min is achieved by doing the diagonal moves from an even vertex, except between
// two odd vertices on an exact diagonal (dx == dy > 0), where two axis moves must replace one diagonal.
double grid_distance(int i0, int j0, int i1, int j1) {
  const int dx = std::abs(i1 - i0), dy = std::abs(j1 - j0);
  double d = std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy);
  if ((i0 + j0) % 2 == 1 && (i1 + j1) % 2 == 1 && dx == dy && dx > 0) d += 2.0 - std::sqrt(2.0);
  return d;
}

Mesh bumpy_sphere(int subdivisions) {
  Mesh m = icosphere(subdivisions);
  for (int i = 0; i < m.num_vertices(); ++i) {
    const double x = m.V(i, 0), y = m.V(i, 1), z = m.V(i, 2);
    m.V.row(i) *= 1.0 + 0.3 * x + 0.2 * y * y + 0.15 * x * y * z;
  }
  return m;
}

TEST(EdgeGraph, CsrSortedSymmetricNoDuplicates) {
  Mesh m = icosphere(2);
  // A non-manifold edge (the first face's first edge) shared by a third triangle, a repeated-corner face, an isolated vertex.
  m.V.conservativeResize(m.num_vertices() + 2, 3);
  const int apex = m.num_vertices() - 2, isolated = m.num_vertices() - 1;
  m.V.row(apex) << 0, 0, 3;
  m.V.row(isolated) << 9, 9, 9;
  m.F.conservativeResize(m.num_faces() + 2, 3);
  m.F.row(m.num_faces() - 2) << m.F(0, 0), m.F(0, 1), apex;
  m.F.row(m.num_faces() - 1) << m.F(0, 0), m.F(0, 0), m.F(0, 1);  // adds no new edge
  const EdgeGraph g = build_edge_graph(m);
  ASSERT_EQ(g.num_vertices(), m.num_vertices());
  // Icosphere(2): 162 vertices, 480 edges; plus two edges to the apex.
  EXPECT_EQ(g.neighbors.size(), 2u * (480 + 2));
  EXPECT_EQ(g.offsets[isolated + 1] - g.offsets[isolated], 0);
  for (int v = 0; v < g.num_vertices(); ++v)
    for (int e = g.offsets[v]; e < g.offsets[v + 1]; ++e) {
      if (e + 1 < g.offsets[v + 1]) {
        EXPECT_LT(g.neighbors[e], g.neighbors[e + 1]);
      }
      EXPECT_NE(g.neighbors[e], v);
      double back = -1.0;
      EXPECT_TRUE(adjacent(g, g.neighbors[e], v, &back));
      EXPECT_EQ(back, g.lengths[e]);
      EXPECT_NEAR(g.lengths[e], (m.V.row(v) - m.V.row(g.neighbors[e])).norm(), 1e-15);
    }
  const EdgeGraph unit = build_edge_graph(grid(4, 4, 1.0));
  // 3x4 + 4x3 axis edges of length 1, 9 diagonals of length sqrt 2.
  EXPECT_NEAR(unit.mean_edge_length(), (24 + 9 * std::sqrt(2.0)) / 33.0, 1e-12);
  Mesh bad = grid(3, 3);
  bad.F(0, 2) = 9;
  EXPECT_THROW(build_edge_graph(bad), InvalidInputError);
}

// The breadth-first renumbering Dijkstra's bucket queue runs on: a permutation of the vertices (the
// isolated one too), each component's vertices consecutive, and the same edges with the same lengths.
TEST(EdgeGraph, BreadthFirstRenumberingIsTheSameGraph) {
  Mesh m = icosphere(2);
  const int n0 = m.num_vertices(), f0 = m.num_faces();
  m.V.conservativeResize(2 * n0 + 1, 3);  // a second sphere and an isolated vertex
  m.V.middleRows(n0, n0) = m.V.topRows(n0).rowwise() + Eigen::RowVector3d(5, 0, 0);
  m.V.row(2 * n0) << 9, 9, 9;
  m.F.conservativeResize(2 * f0, 3);
  m.F.bottomRows(f0) = m.F.topRows(f0).array() + n0;
  const EdgeGraph g = build_edge_graph(m);
  const EdgeGraph::Renumbered& r = g.bfs;
  const auto n = static_cast<std::size_t>(g.num_vertices());
  ASSERT_EQ(r.order.size(), n);
  ASSERT_EQ(r.rank.size(), n);
  ASSERT_EQ(r.offsets.size(), n + 1);
  for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(r.rank[static_cast<std::size_t>(r.order[k])], static_cast<int>(k));
  // Breadth first from each component's least vertex: the first sphere, then the second, then the point.
  for (std::size_t k = 0; k < n; ++k) EXPECT_EQ(r.order[k] < n0 ? 0 : r.order[k] < 2 * n0 ? 1 : 2, k < static_cast<std::size_t>(n0) ? 0 : k < 2 * static_cast<std::size_t>(n0) ? 1 : 2);
  ASSERT_EQ(r.neighbors.size(), g.neighbors.size());
  for (std::size_t k = 0; k < n; ++k) {
    const int v = r.order[k];
    ASSERT_EQ(r.offsets[k + 1] - r.offsets[k], g.offsets[static_cast<std::size_t>(v) + 1] - g.offsets[static_cast<std::size_t>(v)]);
    for (int e = r.offsets[k]; e < r.offsets[k + 1]; ++e) {
      if (e + 1 < r.offsets[k + 1]) {
        EXPECT_LT(r.neighbors[static_cast<std::size_t>(e)], r.neighbors[static_cast<std::size_t>(e) + 1]);
      }
      double length = -1.0;
      EXPECT_TRUE(adjacent(g, v, r.order[static_cast<std::size_t>(r.neighbors[static_cast<std::size_t>(e)])], &length));
      EXPECT_EQ(length, r.lengths[static_cast<std::size_t>(e)]);
    }
  }
}

TEST(Dijkstra, FlatGridMatchesExactLatticeDistanceAndEuclideanBounds) {
  // The bound used: Euclidean <= d <= (octile / Euclidean at 22.5 degrees = sqrt(4 - 2 sqrt2) =
  // 1.0824) * Euclidean + (2 - sqrt2), the last term for the odd-to-odd diagonal case.
  const int nx = 23, ny = 17;
  const Mesh m = grid(nx, ny, 1.0);
  const EdgeGraph g = build_edge_graph(m);
  const double kOctile = std::sqrt(4.0 - 2.0 * std::sqrt(2.0));
  for (const auto& [i0, j0] : {std::pair{0, 0}, std::pair{11, 8}, std::pair{4, 3}, std::pair{22, 5}}) {
    const std::vector<double> d = dijkstra(g, j0 * nx + i0);
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double euclid = std::hypot(i - i0, j - j0);
        const double dv = d[j * nx + i];
        ASSERT_NEAR(dv, grid_distance(i0, j0, i, j), 1e-9) << i0 << "," << j0 << " -> " << i << "," << j;
        EXPECT_GE(dv, euclid - 1e-12);
        EXPECT_LE(dv, kOctile * euclid + (2.0 - std::sqrt(2.0)) + 1e-12);
      }
  }
  // Spacing scales every distance.
  const std::vector<double> d1 = dijkstra(g, 0), d2 = dijkstra(build_edge_graph(grid(nx, ny, 0.25)), 0);
  for (std::size_t v = 0; v < d1.size(); ++v) EXPECT_NEAR(d2[v], 0.25 * d1[v], 1e-12);
}

TEST(Dijkstra, SphereNearGreatCircleDistance) {
  // Edge paths zig-zag: on the icosphere's near-hexagonal lattice the worst direction costs 2/sqrt3 =
  // 1.155, and the 12 five-valent vertices add to that (measured max 1.204 at subdivision 4, mean
  // 1.082). Chords are shorter than arcs, but only by ~1e-4 at this edge length.
  const Mesh m = icosphere(4);
  const EdgeGraph g = build_edge_graph(m);
  for (int src : {0, 100, 2000}) {
    const std::vector<double> d = dijkstra(g, src);
    double sum = 0.0;
    int count = 0;
    for (int v = 0; v < m.num_vertices(); ++v) {
      const double gc = std::acos(std::clamp(m.V.row(src).dot(m.V.row(v)), -1.0, 1.0));
      EXPECT_GE(d[v], 0.999 * gc);
      if (gc < 0.5) continue;  // near pairs: a few edges, ratio dominated by the lattice
      EXPECT_LE(d[v], 1.21 * gc);
      sum += d[v] / gc;
      ++count;
    }
    EXPECT_LT(sum / count, 1.09);
    EXPECT_GT(sum / count, 1.0);
  }
}

// Several sources at once: each vertex's distance is the least of the single-source runs', and its
// nearest source is one that attains it.
TEST(Dijkstra, FromASetIsTheLeastOfItsSourcesAndNamesTheNearest) {
  const Mesh m = icosphere(3);
  const EdgeGraph g = build_edge_graph(m);
  const std::vector<int> sources{0, 77, 500, 501};
  std::vector<std::vector<double>> single;
  for (int s : sources) single.push_back(dijkstra(g, s));
  std::vector<int> nearest;
  const std::vector<double> d = dijkstra_from_set(g, sources, &nearest);
  ASSERT_EQ(nearest.size(), static_cast<std::size_t>(m.num_vertices()));
  for (int v = 0; v < m.num_vertices(); ++v) {
    double least = kUnreachable;
    for (const auto& row : single) least = std::min(least, row[static_cast<std::size_t>(v)]);
    EXPECT_NEAR(d[static_cast<std::size_t>(v)], least, 1e-12);
    const auto k = static_cast<std::size_t>(std::find(sources.begin(), sources.end(), nearest[static_cast<std::size_t>(v)]) - sources.begin());
    ASSERT_LT(k, sources.size());
    EXPECT_NEAR(single[k][static_cast<std::size_t>(v)], least, 1e-12);
  }
  EXPECT_THROW(dijkstra_from_set(g, std::vector<int>{-1}), InvalidInputError);
}

TEST(Dijkstra, SymmetricAndInvariantToRigidMotion) {
  const Mesh m = bumpy_sphere(3);
  const EdgeGraph g = build_edge_graph(m);
  std::vector<int> sources = {0, 7, 99, 321, 640};
  const GeodesicTable t = geodesic_table(g, sources);
  for (int a = 0; a < t.num_sources(); ++a)
    for (int b = 0; b < t.num_sources(); ++b)
      EXPECT_NEAR(t.dist(a, sources[b]), t.dist(b, sources[a]), 1e-12 * t.dist(a, sources[b]) + 1e-15);
  Mesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(-1.3, Eigen::Vector3d(0.2, 1, -0.4).normalized()).toRotationMatrix();
  moved.V = (m.V * R.transpose()).rowwise() + Eigen::RowVector3d(3, 1, -2);
  const GeodesicTable u = geodesic_table(build_edge_graph(moved), sources);
  EXPECT_LT((t.dist - u.dist).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Dijkstra, VertexOrderDoesNotMatter) {
  const Mesh m = bumpy_sphere(3);
  const int n = m.num_vertices();
  std::vector<int> new_to_old(n), old_to_new(n);
  std::iota(new_to_old.begin(), new_to_old.end(), 0);
  std::mt19937 rng(5);
  std::shuffle(new_to_old.begin(), new_to_old.end(), rng);
  for (int i = 0; i < n; ++i) old_to_new[new_to_old[i]] = i;
  Mesh p;
  p.V.resize(n, 3);
  for (int i = 0; i < n; ++i) p.V.row(i) = m.V.row(new_to_old[i]);
  p.F = m.F;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) p.F(f, c) = old_to_new[m.F(f, c)];
  const EdgeGraph gm = build_edge_graph(m), gp = build_edge_graph(p);
  for (int src : {3, 400}) {
    const std::vector<double> a = dijkstra(gm, src), b = dijkstra(gp, old_to_new[src]);
    for (int v = 0; v < n; ++v) ASSERT_NEAR(b[old_to_new[v]], a[v], 1e-12);
  }
}

TEST(GeodesicTable, PathsAreChainsWhoseLengthIsTheDistance) {
  const Mesh m = bumpy_sphere(3);
  const EdgeGraph g = build_edge_graph(m);
  const std::vector<int> sources = {10, 500};
  const GeodesicTable t = geodesic_table(g, sources);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(t.pred(r, sources[r]), -1);
    EXPECT_EQ(t.dist(r, sources[r]), 0.0);
    EXPECT_EQ(t.path(r, sources[r]), std::vector<int>{sources[r]});
    for (int v = 0; v < m.num_vertices(); v += 13) {
      const std::vector<int> p = t.path(r, v);
      ASSERT_GE(p.size(), 1u);
      EXPECT_EQ(p.front(), sources[r]);
      EXPECT_EQ(p.back(), v);
      double length = 0.0;
      for (std::size_t k = 1; k < p.size(); ++k) {
        double e = 0.0;
        ASSERT_TRUE(adjacent(g, p[k - 1], p[k], &e));
        length += e;
        // Every prefix is itself a shortest path (the tree property).
        EXPECT_NEAR(t.dist(r, p[k]), length, 1e-12);
      }
      EXPECT_NEAR(length, t.dist(r, v), 1e-12);
    }
  }
}

TEST(GeodesicTable, DeterministicWhateverTheThreadCount) {
  const Mesh m = bumpy_sphere(3);
  const EdgeGraph g = build_edge_graph(m);
  std::vector<int> sources(24);
  for (int i = 0; i < 24; ++i) sources[i] = i * 26;
  GeodesicTable a;
  {
    ThreadLimit one(1);
    a = geodesic_table(g, sources);
  }
  const GeodesicTable b = geodesic_table(g, sources);
  EXPECT_EQ(a.dist, b.dist);
  EXPECT_EQ(a.pred, b.pred);
  // append_source gives the same rows as the batch.
  GeodesicTable c;
  for (int s : sources) append_source(c, g, s);
  EXPECT_EQ(c.sources, a.sources);
  EXPECT_EQ(c.dist, a.dist);
  EXPECT_EQ(c.pred, a.pred);
}

TEST(Dijkstra, EarlyStopSettlesTheTargetsOnly) {
  const int nx = 30;
  const Mesh m = grid(nx, nx);
  const EdgeGraph g = build_edge_graph(m);
  const std::vector<double> full = dijkstra(g, 0);
  const std::vector<int> targets = {2 * nx + 3, 5, 5};
  std::vector<int> pred;
  const std::vector<double> part = dijkstra(g, 0, targets, &pred);
  ASSERT_EQ(pred.size(), full.size());
  for (int v : targets) EXPECT_EQ(part[v], full[v]);
  int settled = 0;
  for (std::size_t v = 0; v < full.size(); ++v) {
    if (std::isfinite(part[v])) {
      ++settled;
      EXPECT_EQ(part[v], full[v]);
      EXPECT_LE(part[v], full[5] + 1e-12);  // nothing beyond the farthest target (5, 0)
    } else {
      EXPECT_EQ(pred[v], -1);
    }
  }
  EXPECT_LT(settled, 40);
  EXPECT_GT(settled, 10);
  EXPECT_THROW(dijkstra(g, -1), InvalidInputError);
  EXPECT_THROW(dijkstra(g, 0, std::vector<int>{nx * nx}), InvalidInputError);
}

TEST(Dijkstra, OtherComponentsAreUnreachable) {
  const Mesh a = icosphere(2);
  const int na = a.num_vertices();
  Mesh m;
  m.V.resize(2 * na, 3);
  m.V.topRows(na) = a.V;
  m.V.bottomRows(na) = a.V.rowwise() + Eigen::RowVector3d(4, 0, 0);
  m.F.resize(2 * a.num_faces(), 3);
  m.F.topRows(a.num_faces()) = a.F;
  m.F.bottomRows(a.num_faces()) = a.F.array() + na;
  const EdgeGraph g = build_edge_graph(m);
  const std::vector<int> sources = {0, na + 1};
  const GeodesicTable t = geodesic_table(g, sources);
  for (int v = 0; v < na; ++v) {
    EXPECT_TRUE(std::isfinite(t.dist(0, v)));
    EXPECT_EQ(t.dist(0, na + v), kUnreachable);
    EXPECT_EQ(t.pred(0, na + v), -1);
    EXPECT_EQ(t.dist(1, v), kUnreachable);
  }
  EXPECT_TRUE(t.path(0, na + 3).empty());
  // The barycentric estimate never mixes an infinity in: across components it is unreachable, within
  // one it is finite.
  const BarycentricGeodesic bary(t);
  EXPECT_EQ(bary(0, na + 5), kUnreachable);
  EXPECT_TRUE(std::isfinite(bary(3, 40)));
  EXPECT_TRUE(std::isfinite(bary.sigma()));
}

TEST(BarycentricGeodesic, WeightsAndAccuracy) {
  const Mesh m = bumpy_sphere(4);
  const EdgeGraph g = build_edge_graph(m);
  SamplingOptions so;
  so.num_samples = 50;
  const GeodesicTable t = farthest_point_sampling(g, so);
  const BarycentricGeodesic bary(t);
  const int n = m.num_vertices();

  // sigma: mean over samples of the distance to the nearest other sample.
  double s = 0.0;
  for (int r = 0; r < 50; ++r) {
    double nearest = kUnreachable;
    for (int q = 0; q < 50; ++q)
      if (q != r) nearest = std::min(nearest, t.dist(r, t.sources[q]));
    s += nearest / 50.0;
  }
  EXPECT_NEAR(bary.sigma(), s, 1e-12);

  double self_sum = 0.0, self_max = 0.0;
  for (int v = 0; v < n; ++v) {
    // Three distinct nearest samples, weights exp(-g / sigma) normalised (Eq. 12).
    const auto rep = bary.representatives().row(v);
    const auto w = bary.weights().row(v);
    EXPECT_NEAR(w.sum(), 1.0, 1e-12);
    EXPECT_TRUE(rep[0] != rep[1] && rep[1] != rep[2] && rep[0] != rep[2]);
    EXPECT_LE(t.dist(rep[0], v), t.dist(rep[1], v));
    EXPECT_LE(t.dist(rep[1], v), t.dist(rep[2], v));
    for (int r = 0; r < 50; ++r)
      if (r != rep[0] && r != rep[1] && r != rep[2]) {
        EXPECT_GE(t.dist(r, v), t.dist(rep[2], v));
      }
    EXPECT_NEAR(w[1] / w[0], std::exp(-(t.dist(rep[1], v) - t.dist(rep[0], v)) / bary.sigma()), 1e-12);
    const double self = bary(v, v);
    self_sum += self;
    self_max = std::max(self_max, self);
  }
  // g(v, v) is the weighted distance to v's own representatives: of the order of the sampling radius,
  // never a few radii (measured here: mean 0.67 sigma, max 0.95 sigma).
  EXPECT_LT(self_sum / n, 0.75 * bary.sigma());
  EXPECT_LT(self_max, 1.2 * bary.sigma());

  // For far pairs the estimate is close to the true geodesic: |error| is bounded by the distance to
  // the representatives (triangle inequality), so relative to a large distance it is small.
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int far = 0;
  double worst = 0.0;
  for (int trial = 0; trial < 300; ++trial) {
    const int v = pick(rng), vp = pick(rng);
    const double truth = dijkstra(g, v, std::vector<int>{vp})[vp];
    if (truth < 4.0 * bary.sigma()) continue;
    ++far;
    const double err = std::abs(bary(v, vp) - truth);
    EXPECT_LE(err, t.dist(bary.representatives()(v, 2), v) + 1e-12);  // triangle inequality bound
    worst = std::max(worst, err / truth);
  }
  EXPECT_GT(far, 100);
  EXPECT_LT(worst, 0.12);  // measured 0.083 worst, 0.029 mean over 114 pairs beyond 4 sigma
}

// Distances alone run on a bucket queue (Dial's algorithm with buckets just under the shortest edge),
// runs with a predecessor tree on the heap; both must give the same distances bit for bit: on an
// irregular mesh, on a grid full of exact ties, across components, and where the ring of buckets would
// be too large (a zero-length edge, lengths far apart) or a run too long, which fall back to the heap.
TEST(Dijkstra, BucketQueueMatchesTheHeapBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.2, 0.2);
  Mesh bumpy = bumpy_sphere(3);
  for (int i = 0; i < bumpy.num_vertices(); ++i) bumpy.V.row(i) *= 1.0 + 0.3 * jitter(rng);
  Mesh two = icosphere(2);  // two components
  {
    const int n = two.num_vertices(), f = two.num_faces();
    two.V.conservativeResize(2 * n, 3);
    two.V.bottomRows(n) = two.V.topRows(n).rowwise() + Eigen::RowVector3d(5, 0, 0);
    two.F.conservativeResize(2 * f, 3);
    two.F.bottomRows(f) = two.F.topRows(f).array() + n;
  }
  Mesh zero = icosphere(2);  // a corner of the first face repeated at its place: a zero-length edge
  zero.V.conservativeResize(zero.num_vertices() + 1, 3);
  zero.V.row(zero.num_vertices() - 1) = zero.V.row(zero.F(0, 0));
  zero.F.conservativeResize(zero.num_faces() + 1, 3);
  zero.F.row(zero.num_faces() - 1) << zero.F(0, 0), zero.F(0, 1), zero.num_vertices() - 1;
  Mesh spike = grid(6, 6);  // one vertex pulled far out: lengths 1e5 times apart
  spike.V(0, 2) = 1e5;
  const Mesh flat = grid(25, 25);
  // One sliver edge 600 times shorter than the grid's: the ring fits, but a run would pass more
  // buckets than the queue allows, so it gives up part way and the heap takes over; the runs after it
  // must find the queue empty.
  Mesh sliver = grid(10, 10);
  sliver.V.row(1) = sliver.V.row(0) + (sliver.V.row(1) - sliver.V.row(0)) / 600.0;
  for (const Mesh* m : std::vector<const Mesh*>{&sliver, &bumpy, &flat, &two, &zero, &spike}) {
    const EdgeGraph g = build_edge_graph(*m);
    ASSERT_GE(g.max_length, g.min_length);
    for (int source : {0, g.num_vertices() / 3, g.num_vertices() - 1}) {
      std::vector<int> pred;
      const std::vector<double> heap = dijkstra(g, source, {}, &pred);
      const std::vector<double> buckets = dijkstra(g, source);
      ASSERT_EQ(heap.size(), buckets.size());
      for (std::size_t v = 0; v < heap.size(); ++v) ASSERT_EQ(heap[v], buckets[v]) << "vertex " << v << " from " << source;
      // The ball (buckets as well, or the heap) is the row's vertices within the radius.
      double farthest = 0;
      for (double d : heap)
        if (std::isfinite(d)) farthest = std::max(farthest, d);
      const double radius = 0.25 * farthest;
      std::vector<int> within;
      for (int v = 0; v < g.num_vertices(); ++v)
        if (heap[static_cast<std::size_t>(v)] <= radius) within.push_back(v);
      EXPECT_EQ(geodesic_ball(g, source, radius), within);
    }
  }
  EXPECT_EQ(build_edge_graph(zero).min_length, 0.0);  // so its runs took the heap
}

}  // namespace
}  // namespace reodesic

namespace reodesic {
namespace {

TEST(GeodesicBall, IsExactlyTheVerticesWithinTheRadiusInVertexOrder) {
  const EdgeGraph g = build_edge_graph(icosphere(3));
  const std::vector<double> d = dijkstra(g, 17);
  const double radius = 0.3;
  std::vector<int> expected;
  for (int v = 0; v < g.num_vertices(); ++v)
    if (d[static_cast<std::size_t>(v)] <= radius) expected.push_back(v);
  ASSERT_GT(expected.size(), 5u);
  EXPECT_EQ(geodesic_ball(g, 17, radius), expected);
  EXPECT_EQ(geodesic_ball(g, 17, 0.0), std::vector<int>{17});
}

}  // namespace
}  // namespace reodesic
