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

TEST(AverageGeodesicDistance, LargestAtExtremities) {
  // On a long strip the AGD is largest at the two ends and smallest in the middle (Hilaga et al.).
  const int nx = 41, ny = 5;
  const EdgeGraph g = build_edge_graph(grid(nx, ny));
  SamplingOptions o;
  o.num_samples = 20;
  const Eigen::VectorXd agd = average_geodesic_distance(farthest_point_sampling(g, o));
  const int mid = 2 * nx + nx / 2;
  EXPECT_GT(agd[0], 1.5 * agd[mid]);
  EXPECT_GT(agd[nx - 1], 1.5 * agd[mid]);
}

}  // namespace
}  // namespace reodesic
