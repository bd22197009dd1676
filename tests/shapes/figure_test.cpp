// The procedural articulated figure: topology (closed genus-0 manifold; genus 1 with the tunnel),
// identity correspondence between poses, near-isometry, triangle quality and extremities.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <utility>
#include <vector>

#include "reodesic/check/mesh_info.h"
#include "reodesic/core/errors.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/geodesic/dijkstra.h"
#include "reodesic/geodesic/edge_graph.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

Mesh figure(int resolution, double pose, bool tunnel = false) {
  FigureOptions options;
  options.resolution = resolution;
  options.pose = pose;
  options.tunnel = tunnel;
  return articulated_figure(options);
}

Eigen::Vector3d corner(const Mesh& m, int f, int c) { return m.V.row(m.F(f, c)).transpose(); }

// Every directed edge used once and its reverse used once: closed and consistently oriented.
void expect_closed_and_oriented(const Mesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) ++directed[{m.F(f, c), m.F(f, (c + 1) % 3)}];
  int repeated = 0, unpaired = 0;
  for (const auto& [edge, count] : directed) {
    if (count != 1) ++repeated;
    if (!directed.count({edge.second, edge.first})) ++unpaired;
  }
  EXPECT_EQ(repeated, 0);
  EXPECT_EQ(unpaired, 0);
  // Outward orientation: the signed volume (divergence theorem) is positive.
  double volume = 0;
  for (int f = 0; f < m.num_faces(); ++f) volume += corner(m, f, 0).dot(corner(m, f, 1).cross(corner(m, f, 2))) / 6;
  EXPECT_GT(volume, 0.01);
}

std::vector<std::pair<int, int>> edges(const Mesh& m) {
  std::set<std::pair<int, int>> set;
  for (int f = 0; f < m.num_faces(); ++f)
    for (int c = 0; c < 3; ++c) {
      const int a = m.F(f, c), b = m.F(f, (c + 1) % 3);
      set.insert({std::min(a, b), std::max(a, b)});
    }
  return {set.begin(), set.end()};
}

TEST(ArticulatedFigure, CleanPosesAreClosedGenusZeroManifolds) {
  for (int resolution : {1, 2})
    for (double pose : {0.0, 1.0}) {
      SCOPED_TRACE(testing::Message() << "resolution " << resolution << " pose " << pose);
      const Mesh m = figure(resolution, pose);
      const MeshInfo info = mesh_info(m);
      EXPECT_EQ(info.boundary_edges, 0);
      EXPECT_EQ(info.boundary_loops, 0);
      EXPECT_EQ(info.non_manifold_edges, 0);
      EXPECT_EQ(info.non_manifold_vertices, 0);
      EXPECT_EQ(info.connected_components, 1);
      EXPECT_EQ(info.euler_characteristic, 2);
      EXPECT_DOUBLE_EQ(info.genus, 0.0);
      EXPECT_EQ(info.unreferenced_vertices, 0);
      EXPECT_EQ(info.degenerate_faces, 0);
      expect_closed_and_oriented(m);
    }
}

TEST(ArticulatedFigure, VertexCountsFollowTheDocumentedFormula) {
  // 166 cage quads, Catmull-Clark r times, four triangles per quad: V = 2 * 166 * 4^r + 2.
  EXPECT_EQ(figure(0, 0).num_vertices(), 334);
  EXPECT_EQ(figure(1, 0).num_vertices(), 1330);
  const Mesh m = figure(2, 0);
  EXPECT_EQ(m.num_vertices(), 5314);
  EXPECT_EQ(m.num_faces(), 2 * m.num_vertices() - 4);  // closed genus 0: F = 2V - 4
  EXPECT_EQ(articulated_figure().num_vertices(), 5314);  // the default is in the 3K-8K range
}

TEST(ArticulatedFigure, PosesShareConnectivityAndDifferInShape) {
  const Mesh rest = figure(2, 0.0), bent = figure(2, 1.0), half = figure(2, 0.5);
  ASSERT_EQ(rest.num_vertices(), bent.num_vertices());
  ASSERT_EQ(rest.num_vertices(), half.num_vertices());
  EXPECT_TRUE(rest.F == bent.F);
  EXPECT_TRUE(rest.F == half.F);
  const double moved = (bent.V - rest.V).rowwise().norm().maxCoeff();
  EXPECT_GT(moved, 0.4);  // the limbs really are articulated (arm length is about 0.7)
  // The torso and head do not move: only limb vertices are articulated.
  int unmoved = 0;
  for (int v = 0; v < rest.num_vertices(); ++v) unmoved += (bent.V.row(v) - rest.V.row(v)).norm() < 1e-12;
  EXPECT_GT(unmoved, rest.num_vertices() / 5);
  // Deterministic.
  EXPECT_TRUE(figure(2, 1.0).V == bent.V);
}

TEST(ArticulatedFigure, PosesAreNearIsometric) {
  const Mesh rest = figure(2, 0.0), bent = figure(2, 1.0);
  const auto e = edges(rest);
  std::vector<double> ratio;
  for (const auto& [a, b] : e) ratio.push_back((bent.V.row(a) - bent.V.row(b)).norm() / (rest.V.row(a) - rest.V.row(b)).norm());
  const auto share_within = [&](double tolerance) {
    return static_cast<double>(std::count_if(ratio.begin(), ratio.end(),
                                             [&](double r) { return std::abs(r - 1) <= tolerance; })) /
           static_cast<double>(ratio.size());
  };
  EXPECT_GT(share_within(1e-9), 0.6);  // away from the joints the limbs move rigidly
  EXPECT_GT(share_within(0.10), 0.88);
  EXPECT_GT(share_within(0.30), 0.98);
  EXPECT_GT(*std::min_element(ratio.begin(), ratio.end()), 0.5);
  EXPECT_LT(*std::max_element(ratio.begin(), ratio.end()), 1.6);
  // Geodesic distances change little: the property the matcher relies on.
  const EdgeGraph g_rest = build_edge_graph(rest), g_bent = build_edge_graph(bent);
  for (int source : {0, 1000, 4000}) {
    const auto d0 = dijkstra(g_rest, source), d1 = dijkstra(g_bent, source);
    double relative = 0;
    int counted = 0;
    for (int v = 0; v < rest.num_vertices(); ++v)
      if (d0[v] > 0.1) {
        relative += std::abs(d1[v] - d0[v]) / d0[v];
        ++counted;
      }
    EXPECT_LT(relative / counted, 0.07) << "source " << source;
  }
  // Surface area is nearly preserved too.
  EXPECT_NEAR(mesh_info(bent).surface_area / mesh_info(rest).surface_area, 1.0, 0.02);
}

TEST(ArticulatedFigure, TrianglesAreWellShapedInBothPoses) {
  for (double pose : {0.0, 1.0}) {
    const Mesh m = figure(2, pose);
    double min_angle = std::numbers::pi;
    for (int f = 0; f < m.num_faces(); ++f)
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3d p = corner(m, f, c), q = corner(m, f, (c + 1) % 3), r = corner(m, f, (c + 2) % 3);
        const double cosine = (q - p).normalized().dot((r - p).normalized());
        min_angle = std::min(min_angle, std::acos(std::clamp(cosine, -1.0, 1.0)));
      }
    EXPECT_GT(min_angle * 180 / std::numbers::pi, 10.0) << "pose " << pose;
  }
}

TEST(ArticulatedFigure, HasFiveExtremities) {
  // Local maxima of the average geodesic distance (estimated from 24 spread sources): the head top,
  // both hands and both feet, in both poses.
  for (double pose : {0.0, 1.0}) {
    SCOPED_TRACE(testing::Message() << "pose " << pose);
    const Mesh m = figure(1, pose);
    const EdgeGraph g = build_edge_graph(m);
    const int n = m.num_vertices();
    std::vector<double> agd(n, 0.0);
    for (int k = 0; k < 24; ++k) {
      const auto d = dijkstra(g, k * n / 24);
      for (int v = 0; v < n; ++v) agd[v] += d[v] / 24;
    }
    // A tip is the vertex of largest AGD within a ball of radius 0.15 around it.
    std::vector<int> tips;
    for (int v = 0; v < n; ++v) {
      bool is_max = true;
      for (int u = 0; u < n && is_max; ++u)
        if ((m.V.row(u) - m.V.row(v)).norm() < 0.15 && agd[u] > agd[v]) is_max = false;
      if (is_max) tips.push_back(v);
    }
    ASSERT_EQ(tips.size(), 5u);
    for (std::size_t i = 0; i < tips.size(); ++i)
      for (std::size_t j = i + 1; j < tips.size(); ++j) EXPECT_GT((m.V.row(tips[i]) - m.V.row(tips[j])).norm(), 0.2);
    // One tip is the head top (the highest point), two are the lowest points of the feet.
    int top = 0;
    m.V.col(2).maxCoeff(&top);
    EXPECT_TRUE(std::any_of(tips.begin(), tips.end(), [&](int t) { return (m.V.row(t) - m.V.row(top)).norm() < 0.05; }));
    EXPECT_EQ(std::count_if(tips.begin(), tips.end(), [&](int t) { return m.V(t, 2) < 0.2; }), 2);
  }
}

TEST(ArticulatedFigure, TunnelRaisesGenusByOne) {
  for (int resolution : {1, 2}) {
    SCOPED_TRACE(testing::Message() << "resolution " << resolution);
    const Mesh clean = figure(resolution, 1.0);
    const Mesh tunnel = figure(resolution, 1.0, true);
    const MeshInfo info = mesh_info(tunnel);
    EXPECT_EQ(info.boundary_edges, 0);
    EXPECT_EQ(info.non_manifold_edges, 0);
    EXPECT_EQ(info.non_manifold_vertices, 0);
    EXPECT_EQ(info.connected_components, 1);
    EXPECT_EQ(info.euler_characteristic, 0);
    EXPECT_DOUBLE_EQ(info.genus, 1.0);
    EXPECT_EQ(info.degenerate_faces, 0);
    expect_closed_and_oriented(tunnel);
    // Original vertices keep their indices and positions; the tube's vertices come after them; the
    // removed disc interiors stay as unreferenced vertices.
    ASSERT_GT(tunnel.num_vertices(), clean.num_vertices());
    EXPECT_TRUE(tunnel.V.topRows(clean.num_vertices()) == clean.V);
    EXPECT_GT(info.unreferenced_vertices, 0);
    const auto used = referenced_vertices(tunnel);
    EXPECT_EQ(static_cast<int>(used.size()), tunnel.num_vertices() - info.unreferenced_vertices);
    EXPECT_EQ(used.back(), tunnel.num_vertices() - 1);
  }
}

TEST(ArticulatedFigure, TunnelIsAShortcutBetweenHandAndHip) {
  const Mesh clean = figure(1, 1.0), tunnel = figure(1, 1.0, true);
  // A tube vertex is close to both a hand vertex and a hip vertex: the geodesic between those two,
  // long on the clean figure (up the arm, across the shoulder, down the torso), becomes short.
  const int tube = tunnel.num_vertices() - 1;
  int hand = -1, hip = -1;
  double hand_d = 1e9, hip_d = 1e9;
  const auto used = referenced_vertices(tunnel);
  const Mesh rest = figure(1, 0.0);
  for (int v : used) {
    if (v >= clean.num_vertices()) continue;
    const double d = (tunnel.V.row(v) - tunnel.V.row(tube)).norm();
    const bool on_arm = rest.V(v, 0) > 0.3;  // in the rest pose the arm is out along +x
    if (on_arm && d < hand_d) hand_d = d, hand = v;
    if (!on_arm && d < hip_d) hip_d = d, hip = v;
  }
  ASSERT_GE(hand, 0);
  ASSERT_GE(hip, 0);
  const double clean_d = dijkstra(build_edge_graph(clean), hand)[hip];
  const double tunnel_d = dijkstra(build_edge_graph(tunnel), hand)[hip];
  EXPECT_GT(clean_d, 0.5);
  EXPECT_LT(tunnel_d, 0.15);
}

TEST(ArticulatedFigure, TunnelConnectivityIsTheSameInEveryPose) {
  const Mesh bent = figure(1, 1.0, true), rest = figure(1, 0.0, true);
  EXPECT_EQ(bent.num_vertices(), rest.num_vertices());
  EXPECT_TRUE(bent.F == rest.F);
  EXPECT_EQ(mesh_info(rest).euler_characteristic, 0);
}

TEST(ArticulatedFigure, RejectsBadOptions) {
  EXPECT_THROW(figure(-1, 0), InvalidInputError);
  EXPECT_THROW(figure(5, 0), InvalidInputError);
  EXPECT_THROW(figure(1, std::nan("")), InvalidInputError);
}

TEST(DemoCommand, WritesTheFigureDataSet) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("reodesic_demo_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const fs::path out = fs::temp_directory_path() / ("reodesic_demo_out_" + std::to_string(::getpid()));
  const std::string cmd = std::string(REODESIC_CLI) + " demo --resolution 1 --write " + dir.string() + " > " +
                          out.string();
  const int status = std::system(cmd.c_str());
  fs::remove(out);
  ASSERT_EQ(status, 0);
  const Mesh rest = read_mesh(dir / "meshes" / "figure_pose0.off");
  const Mesh bent = read_mesh(dir / "meshes" / "figure_pose1.off");
  const Mesh tunnel = read_mesh(dir / "meshes" / "figure_tunnel.off");
  EXPECT_TRUE(rest.F == figure(1, 0.0).F);
  EXPECT_LT((bent.V - figure(1, 1.0).V).cwiseAbs().maxCoeff(), 1e-5);
  EXPECT_EQ(mesh_info(tunnel).genus, 1.0);
  // Identity truth over every vertex (clean) and over the referenced original vertices (tunnel).
  const auto truth = read_truth(dir / "truth" / "figure_pose0__figure_pose1.txt");
  ASSERT_EQ(static_cast<int>(truth.size()), rest.num_vertices());
  for (const auto& [i, j] : truth) EXPECT_EQ(i, j);
  const auto tunnel_truth = read_truth(dir / "truth" / "figure_tunnel__figure_pose1.txt");
  EXPECT_EQ(static_cast<int>(tunnel_truth.size()), rest.num_vertices() - mesh_info(tunnel).unreferenced_vertices);
  std::ifstream pairs(dir / "pairs.tsv");
  std::string header;
  std::getline(pairs, header);
  EXPECT_EQ(header, "source\ttarget\ttruth");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace reodesic
