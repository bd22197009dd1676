// Farthest-point sampling (Section 4.5) and AGD (Section 4.9).
#include "reodesic/sampling/farthest_point.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

TEST(FarthestPointSampling, StartsAtExtremitiesOfAGrid) {
  // From the centre of a rectangle the farthest vertex is one of the four corners, and the second
  // sample is the corner opposite the first. (The third is not a corner: a point on a long side is
  // farther from both chosen corners than the two remaining corners are.)
  const int nx = 21, ny = 13;
  const EdgeGraph g = build_edge_graph(grid(nx, ny));
  SamplingOptions o;
  o.num_samples = 3;
  o.seed_vertex = (ny / 2) * nx + nx / 2;
  const GeodesicTable t = farthest_point_sampling(g, o);
  ASSERT_EQ(t.num_sources(), 3);
  const std::set<int> corners = {0, nx - 1, (ny - 1) * nx, ny * nx - 1};
  for (int k = 0; k < 2; ++k) EXPECT_TRUE(corners.count(t.sources[k])) << "sample " << k << " = " << t.sources[k];
  EXPECT_FALSE(corners.count(t.sources[2]));
  EXPECT_TRUE(t.sources[2] / nx == 0 || t.sources[2] / nx == ny - 1);  // on a long side
  const int a = t.sources[0], b = t.sources[1];
  EXPECT_EQ(a % nx + b % nx, nx - 1);
  EXPECT_EQ(a / nx + b / nx, ny - 1);
  // Seed in a corner: the first sample is the opposite corner.
  o.seed_vertex = 0;
  EXPECT_EQ(farthest_point_sampling(g, o).sources[0], ny * nx - 1);
}

TEST(FarthestPointSampling, DistinctSamplesWithNonIncreasingCoverRadius) {
  Mesh m = icosphere(4);
  for (int i = 0; i < m.num_vertices(); ++i) m.V.row(i) *= 1.0 + 0.4 * m.V(i, 0) * m.V(i, 0);
  const EdgeGraph g = build_edge_graph(m);
  SamplingOptions o;  // N = 50
  const GeodesicTable t = farthest_point_sampling(g, o);
  ASSERT_EQ(t.num_sources(), 50);
  ASSERT_EQ(t.dist.rows(), 50);
  ASSERT_EQ(t.dist.cols(), m.num_vertices());
  EXPECT_EQ(std::set<int>(t.sources.begin(), t.sources.end()).size(), 50u);
  // The distance of sample k to the earlier samples (the cover radius when it was chosen) never
  // grows, and sample k is the argmax of that distance (ties to the lower index).
  double previous = kUnreachable;
  for (int k = 1; k < 50; ++k) {
    std::vector<double> cover(static_cast<std::size_t>(m.num_vertices()), kUnreachable);
    for (int r = 0; r < k; ++r)
      for (int v = 0; v < m.num_vertices(); ++v) cover[v] = std::min(cover[v], t.dist(r, v));
    const auto it = std::max_element(cover.begin(), cover.end());  // first maximum: lowest index
    EXPECT_EQ(t.sources[k], static_cast<int>(it - cover.begin())) << "sample " << k;
    EXPECT_LE(*it, previous);
    previous = *it;
  }
  // Rows are the samples' own Dijkstra runs.
  for (int r : {0, 17, 49}) {
    const std::vector<double> d = dijkstra(g, t.sources[r]);
    for (int v = 0; v < m.num_vertices(); ++v) ASSERT_EQ(t.dist(r, v), d[v]);
  }
  // First sample: farthest from the seed.
  const std::vector<double> from_seed = dijkstra(g, o.seed_vertex);
  EXPECT_EQ(t.sources[0], static_cast<int>(std::max_element(from_seed.begin(), from_seed.end()) - from_seed.begin()));
}

TEST(FarthestPointSampling, OnlyTheSeedComponentAndErrors) {
  const Mesh a = icosphere(1);  // 42 vertices
  const int na = a.num_vertices();
  Mesh m;
  m.V.resize(2 * na, 3);
  m.V.topRows(na) = a.V;
  m.V.bottomRows(na) = a.V.rowwise() + Eigen::RowVector3d(5, 0, 0);
  m.F.resize(2 * a.num_faces(), 3);
  m.F.topRows(a.num_faces()) = a.F;
  m.F.bottomRows(a.num_faces()) = a.F.array() + na;
  const EdgeGraph g = build_edge_graph(m);
  SamplingOptions o;
  o.num_samples = 42;
  o.seed_vertex = na + 3;
  const GeodesicTable t = farthest_point_sampling(g, o);
  for (int s : t.sources) EXPECT_GE(s, na);
  o.num_samples = 43;  // more than the component holds
  EXPECT_THROW(farthest_point_sampling(g, o), InvalidInputError);
  o.num_samples = 5;
  o.seed_vertex = 2 * na;
  EXPECT_THROW(farthest_point_sampling(g, o), InvalidInputError);

  // AGD: mean over the reaching rows; unreachable where no sample reaches.
  o.seed_vertex = 0;
  const GeodesicTable u = farthest_point_sampling(g, o);
  const Eigen::VectorXd agd = average_geodesic_distance(u);
  for (int v = 0; v < na; ++v) EXPECT_NEAR(agd[v], u.dist.col(v).mean(), 1e-12);
  for (int v = na; v < 2 * na; ++v) EXPECT_EQ(agd[v], kUnreachable);
}

TEST(FarthestPointSampling, FirstSamplesAreExtremitiesOfARealBody) {
  // SCAPE mesh000 (a standing human): the first five samples (the brute-force M = 5 of Section 4.5)
  // should be the hands, feet and head, i.e. vertices whose AGD is among the highest on the body.
  const std::filesystem::path path = REODESIC_DATA_DIR "/scape/meshes/mesh000.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Mesh m = normalize_unit_area(read_mesh(path)).mesh;
  const GeodesicTable t = farthest_point_sampling(build_edge_graph(m));
  ASSERT_EQ(t.num_sources(), 50);
  const Eigen::VectorXd agd = average_geodesic_distance(t);
  std::vector<double> sorted(agd.data(), agd.data() + agd.size());
  std::sort(sorted.begin(), sorted.end());
  const double top_quarter = sorted[sorted.size() * 3 / 4];
  for (int k = 0; k < 5; ++k) EXPECT_GE(agd[t.sources[k]], top_quarter) << "sample " << k;
  // And the sampling covers the body: after 50 samples no vertex is far from one.
  double cover = 0.0;
  for (int v = 0; v < m.num_vertices(); ++v) cover = std::max(cover, t.dist.col(v).minCoeff());
  EXPECT_LT(cover, 0.25 * sorted.back());
}

// A 41 x 5 strip and its AGD from 20 farthest-point samples.
constexpr int kStripX = 41, kStripY = 5;
struct Strip {
  EdgeGraph graph = build_edge_graph(grid(kStripX, kStripY));
  Eigen::VectorXd agd;
  Strip() {
    SamplingOptions o;
    o.num_samples = 20;
    agd = average_geodesic_distance(farthest_point_sampling(graph, o));
  }
};

TEST(AverageGeodesicDistance, LargestAtExtremities) {
  // On a long strip the AGD is largest at the two ends and smallest in the middle (Hilaga et al.).
  const Strip strip;
  const Eigen::VectorXd& agd = strip.agd;
  const int nx = kStripX;
  const int mid = 2 * nx + nx / 2;
  EXPECT_GT(agd[0], 1.5 * agd[mid]);
  EXPECT_GT(agd[nx - 1], 1.5 * agd[mid]);
}

TEST(FarthestPointSampling, StartsFromTheGivenFirstSamples) {
  // The given vertices come first, in their order (duplicates and vertices of another component
  // dropped); the farthest-point rule continues from them, so sample 3 is the vertex farthest from both.
  const int nx = 21, ny = 13;
  const Mesh one = grid(nx, ny);
  Mesh two = one;  // a second, disjoint copy of the grid
  two.V.conservativeResize(2 * one.num_vertices(), 3);
  two.V.bottomRows(one.num_vertices()) = one.V.rowwise() + Eigen::RowVector3d(100, 0, 0);
  two.F.conservativeResize(2 * one.num_faces(), 3);
  two.F.bottomRows(one.num_faces()) = one.F.array() + one.num_vertices();
  const EdgeGraph g = build_edge_graph(two);
  SamplingOptions o;
  o.num_samples = 4;
  const int centre = (ny / 2) * nx + nx / 2, corner = 0;
  o.first = {centre, one.num_vertices() + 5, centre, corner};
  const GeodesicTable t = farthest_point_sampling(g, o);
  ASSERT_EQ(t.num_sources(), 4);
  EXPECT_EQ(t.sources[0], centre);
  EXPECT_EQ(t.sources[1], corner);
  // Sample 2 is the vertex of the first grid farthest from both given samples.
  double cover2 = 0;
  for (int v = 0; v < one.num_vertices(); ++v) cover2 = std::max(cover2, std::min(t.dist(0, v), t.dist(1, v)));
  EXPECT_EQ(std::min(t.dist(0, t.sources[2]), t.dist(1, t.sources[2])), cover2);
  EXPECT_NE(t.sources[3], t.sources[2]);
  for (int k = 0; k < 4; ++k) EXPECT_LT(t.sources[k], one.num_vertices());
  EXPECT_EQ(t.dist(0, centre), 0.0);  // each row is the distance field of its own sample
  EXPECT_EQ(t.dist(1, corner), 0.0);
}

// A path graph 0 - 1 - ... - (n-1) with unit edges, built by hand.
EdgeGraph path_graph(int n) {
  EdgeGraph g;
  g.offsets.push_back(0);
  for (int v = 0; v < n; ++v) {
    if (v > 0) g.neighbors.push_back(v - 1);
    if (v + 1 < n) g.neighbors.push_back(v + 1);
    g.offsets.push_back(static_cast<int>(g.neighbors.size()));
  }
  g.lengths.assign(g.neighbors.size(), 1.0);
  return g;
}

TEST(AgdPersistence, EachMaximumLastsUntilItsRegionMeetsAHigherOne) {
  // Peaks 3 (at 1), 5 (at 3) and 4 (at 5): sweeping down from 5, the peak 4 meets 5's region at
  // vertex 4 (value 2), the peak 3 meets it at vertex 2 (value 1); the highest lasts for ever.
  const EdgeGraph g = path_graph(7);
  Eigen::VectorXd f(7);
  f << 0, 3, 1, 5, 2, 4, 0;
  const Eigen::VectorXd p = agd_persistence(g, f);
  EXPECT_TRUE(std::isinf(p[3]));
  EXPECT_DOUBLE_EQ(p[5], 4 - 2);
  EXPECT_DOUBLE_EQ(p[1], 3 - 1);
  for (int v : {0, 2, 4, 6}) EXPECT_EQ(p[v], 0) << v;
  // Two components: each has its own highest vertex, which lasts for ever.
  EdgeGraph two = path_graph(7);
  two.neighbors = {1, 0, 2, 1, 4, 3, 5, 4, 6, 5};  // the edge 2 - 3 removed
  two.offsets = {0, 1, 3, 4, 5, 7, 9, 10};
  two.lengths.assign(two.neighbors.size(), 1.0);
  const Eigen::VectorXd q = agd_persistence(two, f);
  EXPECT_TRUE(std::isinf(q[1]));
  EXPECT_TRUE(std::isinf(q[3]));
  EXPECT_DOUBLE_EQ(q[5], 2);
}

TEST(AgdExtremities, ByPersistenceABumpOnALimbGivesWayToATip) {
  // A high bump (5.8, at 3) next to the highest peak (6, at 1) and a lower tip (5, at 5) at the end of
  // its own limb: the largest two are the peak and the bump, the most persistent the peak and the tip.
  const EdgeGraph g = path_graph(7);
  Eigen::VectorXd f(7);
  f << 0, 6, 5.5, 5.8, 1, 5, 0;
  EXPECT_EQ(agd_extremities(g, f, 2, 0.5), (std::vector<int>{1, 3}));
  EXPECT_EQ(agd_extremities(g, f, 2, 0.5, /*by_persistence=*/true), (std::vector<int>{1, 5}));
  EXPECT_EQ(agd_extremities(g, f, 5, 0.5, true), (std::vector<int>{1, 5, 3}));
}

TEST(AgdExtremities, OneMaximumAtEachEndOfAStrip) {
  // On a 41 x 5 strip AGD peaks at the corners; within a radius wider than the strip the two corners of
  // an end are one peak, so however many extremities are asked for there are exactly two, one per end.
  const Strip strip;
  const EdgeGraph& g = strip.graph;
  const Eigen::VectorXd& agd = strip.agd;
  const int nx = kStripX;
  const std::vector<int> e = agd_extremities(g, agd, 5, 6.0);
  ASSERT_EQ(e.size(), 2u);
  std::set<int> ends;
  for (int v : e) ends.insert(v % nx);
  EXPECT_EQ(ends, (std::set<int>{0, nx - 1}));
  EXPECT_GE(agd[e[0]], agd[e[1]]);  // largest first
  // With a radius of one edge every corner is its own peak (the grid is symmetric up to ties, which
  // go to the lower index), and the count caps the answer.
  EXPECT_EQ(agd_extremities(g, agd, 3, 1.0).size(), 3u);
  EXPECT_TRUE(agd_extremities(g, agd, 0, 6.0).empty());
}

// The figure in one pose with and without the tube from the left hand to the left hip (vertex ids
// shared: the tube's are appended), their graphs, samples and sampling radii, and the clean figure's
// five AGD extremities.
struct FigureWithTunnel {
  explicit FigureWithTunnel(double pose) {
    FigureOptions f;
    f.pose = pose;
    clean = normalize_unit_area(articulated_figure(f)).mesh;
    f.tunnel = true;
    noisy = normalize_unit_area(articulated_figure(f)).mesh;
    gc = build_edge_graph(clean);
    gn = build_edge_graph(noisy);
    tc = farthest_point_sampling(gc);
    tn = farthest_point_sampling(gn);
    rc = sampling_radius(tc);
    rn = sampling_radius(tn);
    extremities = agd_extremities(gc, average_geodesic_distance(tc), 5, rc);
    for (int v : extremities) from_clean.push_back(dijkstra(gc, v));
  }
  // How many of `found` lie within a sampling radius (on the clean figure) of a clean extremity; a
  // vertex of the tube is on no clean figure.
  int agreeing(const std::vector<int>& found) const {
    int n = 0;
    for (int v : found) {
      if (v >= clean.num_vertices()) continue;
      double best = kUnreachable;
      for (const auto& row : from_clean) best = std::min(best, row[static_cast<std::size_t>(v)]);
      n += best < rc;
    }
    return n;
  }
  Mesh clean, noisy;
  EdgeGraph gc, gn;
  GeodesicTable tc, tn;
  double rc = 0, rn = 0;
  std::vector<int> extremities;
  std::vector<std::vector<double>> from_clean;
};

TEST(AgdExtremities, SurviveATunnelThatFarthestPointSamplingDoesNot) {
  // The figure's second pose with and without a tube from the left hand to the left hip. Without it
  // both rules give the two hands, the two feet and the head. With it the tube shortens every path to
  // the left hand, farthest-point sampling puts two of its five samples on the torso, and AGD maxima
  // keep four of the five extremities (all but the left hand, whose tip is no longer a maximum: the
  // tube makes it nearer to everything than the elbow).
  const FigureWithTunnel fig(1.0);
  const std::vector<int> en = agd_extremities(fig.gn, average_geodesic_distance(fig.tn), 5, fig.rn);
  ASSERT_EQ(fig.extremities.size(), 5u);
  ASSERT_EQ(en.size(), 5u);
  const std::vector<int> fps_clean(fig.tc.sources.begin(), fig.tc.sources.begin() + 5);
  const std::vector<int> fps_noisy(fig.tn.sources.begin(), fig.tn.sources.begin() + 5);
  EXPECT_EQ(fig.agreeing(fps_clean), 5);
  EXPECT_EQ(fig.agreeing(en), 4);
  EXPECT_LE(fig.agreeing(fps_noisy), 3);
}

// An open tube: `around` vertices on each of `rings` unit-spaced rings of circumference `around`
// (so that an edge is about one unit either way), with its faces.
Mesh open_tube(int around, int rings) {
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(around) * rings, 3);
  const double r = around / (2 * M_PI);
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < around; ++i)
      m.V.row(j * around + i) << r * std::cos(2 * M_PI * i / around), r * std::sin(2 * M_PI * i / around), 1.0 * j;
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j + 1 < rings; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around, c = a + around, d = b + around;
      f.push_back({a, b, d});
      f.push_back({a, d, c});
    }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = f[k];
  return m;
}

// A torus of `around` unit-spaced vertices round its tube and `along` round its axis (edges about a
// unit either way).
Mesh torus(int along, int around) {
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(along) * around, 3);
  const double R = along / (2 * M_PI), r = around / (2 * M_PI);
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const double a = 2 * M_PI * j / along, b = 2 * M_PI * i / around;
      m.V.row(j * around + i) << (R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b);
    }
  std::vector<Eigen::Vector3i> f;
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around, c = ((j + 1) % along) * around + i,
                d = ((j + 1) % along) * around + (i + 1) % around;
      f.push_back({a, b, d});
      f.push_back({a, d, c});
    }
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t k = 0; k < f.size(); ++k) m.F.row(static_cast<Eigen::Index>(k)) = f[k];
  return m;
}

TEST(BallFronts, AHandleThroughTheBallIsTwoFrontsInOnePartOfTheOutside) {
  // An open tube 12 around and 41 long: a ball in its middle wider than half the circumference wraps
  // round it, with a front towards each end, and cuts the tube in two (a limb's middle: no handle); a
  // narrower one is a disc on the wall; one at an open end has a single front; one over the whole
  // tube none.
  const EdgeGraph tube = build_edge_graph(open_tube(12, 41));
  const int middle = 20 * 12, end = 0;
  auto expect = [](BallFronts b, int fronts, int parts) {
    EXPECT_EQ(b.fronts, fronts);
    EXPECT_EQ(b.outside_parts, parts);
  };
  expect(ball_fronts(tube, middle, 2.0), 1, 1);
  expect(ball_fronts(tube, middle, 9.0), 2, 2);
  EXPECT_EQ(ball_fronts(tube, middle, 9.0).handles(), 0);
  expect(ball_fronts(tube, end, 9.0), 1, 1);
  expect(ball_fronts(tube, middle, 100.0), 0, 0);
  // The same tube closed into a torus: its two fronts meet again round the ring, a handle.
  const EdgeGraph ring = build_edge_graph(torus(60, 12));
  expect(ball_fronts(ring, 0, 9.0), 2, 1);
  EXPECT_EQ(ball_fronts(ring, 0, 9.0).handles(), 1);
  EXPECT_EQ(ball_fronts(ring, 0, 2.0).handles(), 0);
  // A flat grid with a hole (the faces round its centre vertex removed): a ball round the hole is
  // still a disc as far as its fronts go, one.
  Mesh holed = grid(20, 20);
  const int centre = 10 * 21 + 10;
  std::vector<Eigen::Vector3i> kept;
  for (Eigen::Index k = 0; k < holed.F.rows(); ++k)
    if ((holed.F.row(k).array() != centre).all()) kept.push_back(holed.F.row(k));
  holed.F.resize(static_cast<Eigen::Index>(kept.size()), 3);
  for (std::size_t k = 0; k < kept.size(); ++k) holed.F.row(static_cast<Eigen::Index>(k)) = kept[k];
  expect(ball_fronts(build_edge_graph(holed), centre + 1, 5.0), 1, 1);
  // A front of fewer than min_size vertices does not count (each ring-shaped front here has 12-24).
  expect(ball_fronts(ring, 0, 9.0, 3 * 12), 0, 0);
}

TEST(AgdExtremities, PassOverTheMiddleOfATunnelsTube) {
  // The figure in its rest pose with the tube from the left hand to the left hip, which is long there
  // (the hand hangs far from the hip): the middle of the tube is as far from everything as a tip, and
  // plain AGD maxima take it (a vertex appended for the tube) in place of the left hand. Passing over
  // maxima with a handle through their ball of half a sampling radius, the five are the clean
  // figure's.
  const FigureWithTunnel fig(0.0);
  const Eigen::VectorXd agd = average_geodesic_distance(fig.tn);
  const double tip_radius = 0.5 * fig.rn;
  const std::vector<int> plain = agd_extremities(fig.gn, agd, 5, fig.rn);
  const std::vector<int> tips = agd_extremities(fig.gn, agd, 5, fig.rn, false, tip_radius);
  ASSERT_EQ(fig.extremities.size(), 5u);
  ASSERT_EQ(plain.size(), 5u);
  ASSERT_EQ(tips.size(), 5u);
  auto on_tube = [&](int v) { return v >= fig.clean.num_vertices(); };
  EXPECT_EQ(std::count_if(plain.begin(), plain.end(), on_tube), 1);
  EXPECT_EQ(std::count_if(tips.begin(), tips.end(), on_tube), 0);
  for (int v : tips) EXPECT_EQ(ball_fronts(fig.gn, v, tip_radius).handles(), 0) << v;
  for (int v : plain) {
    if (on_tube(v)) {
      EXPECT_GE(ball_fronts(fig.gn, v, tip_radius).handles(), 1) << v;
    }
  }
  EXPECT_EQ(fig.agreeing(tips), 5);
  EXPECT_EQ(fig.agreeing(plain), 4);
}

}  // namespace
}  // namespace reodesic
