#include "reodesic/check/mesh_info.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/io/mesh_io.h"
#include "../match/test_shapes.h"

namespace reodesic {
namespace {

Mesh make_mesh(const std::vector<std::array<double, 3>>& v, const std::vector<std::array<int, 3>>& f) {
  Mesh m;
  m.V.resize(static_cast<Eigen::Index>(v.size()), 3);
  for (std::size_t i = 0; i < v.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) << v[i][0], v[i][1], v[i][2];
  m.F.resize(static_cast<Eigen::Index>(f.size()), 3);
  for (std::size_t i = 0; i < f.size(); ++i) m.F.row(static_cast<Eigen::Index>(i)) << f[i][0], f[i][1], f[i][2];
  return m;
}

Mesh tetrahedron() {
  return make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

// An n by m grid of quads (two triangles each), optionally glued across u and/or v.
Mesh grid(int n, int m, bool wrap_u, bool wrap_v) {
  const int nu = wrap_u ? n : n + 1, nv = wrap_v ? m : m + 1;
  std::vector<std::array<double, 3>> v;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * M_PI * i / n, b = 2 * M_PI * j / m;
      if (wrap_u && wrap_v) v.push_back({(2 + std::cos(b)) * std::cos(a), (2 + std::cos(b)) * std::sin(a), std::sin(b)});
      else if (wrap_u) v.push_back({std::cos(a), std::sin(a), 1.0 * j});
      else v.push_back({1.0 * i, 1.0 * j, 0.0});
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  std::vector<std::array<int, 3>> f;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return make_mesh(v, f);
}

void expect_clean(const MeshInfo& info) {
  EXPECT_EQ(info.non_manifold_edges, 0);
  EXPECT_EQ(info.non_manifold_vertices, 0);
  EXPECT_EQ(info.degenerate_faces, 0);
  EXPECT_EQ(info.unreferenced_vertices, 0);
}

TEST(MeshInfo, TetrahedronIsAClosedSphere) {
  const MeshInfo info = mesh_info(tetrahedron());
  EXPECT_EQ(info.vertices, 4);
  EXPECT_EQ(info.faces, 4);
  EXPECT_EQ(info.edges, 6);
  EXPECT_EQ(info.connected_components, 1);
  EXPECT_EQ(info.boundary_loops, 0);
  EXPECT_EQ(info.boundary_edges, 0);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.genus, 0);
  expect_clean(info);
  EXPECT_NEAR(info.surface_area, 1.5 + std::sqrt(3.0) / 2, 1e-14);
  EXPECT_NEAR(info.mean_edge_length, (3 + 3 * std::sqrt(2.0)) / 6, 1e-14);  // unique edges, each once
  EXPECT_EQ(info.bbox_min, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(info.bbox_max, (std::array<double, 3>{1, 1, 1}));
  EXPECT_EQ(info.inward_faces, 0);  // wound outward
  // Wound the other way, every face is inward; with one face reversed, that face.
  Mesh inverted = tetrahedron();
  for (int f = 0; f < 4; ++f) std::swap(inverted.F(f, 1), inverted.F(f, 2));
  EXPECT_EQ(mesh_info(inverted).inward_faces, 4);
  Mesh one = tetrahedron();
  std::swap(one.F(2, 1), one.F(2, 2));
  EXPECT_EQ(mesh_info(one).inward_faces, 1);
  EXPECT_EQ(info.seam_vertices, 0);
  // Two triangles sharing an edge, the second with its own copies of the edge's ends: a seam of 2.
  const Mesh seam = make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {4, 3, 5}});
  EXPECT_EQ(mesh_info(seam).seam_vertices, 2);
  EXPECT_EQ(mesh_info(seam).connected_components, 2);  // as read: the copies cut the square in two
}

TEST(MeshInfo, TorusGridHasGenusOne) {
  const MeshInfo info = mesh_info(grid(7, 5, true, true));
  EXPECT_EQ(info.vertices, 35);
  EXPECT_EQ(info.faces, 70);
  EXPECT_EQ(info.edges, 105);
  EXPECT_EQ(info.euler_characteristic, 0);
  EXPECT_EQ(info.genus, 1);
  EXPECT_EQ(info.boundary_loops, 0);
  EXPECT_EQ(info.connected_components, 1);
  expect_clean(info);
}

TEST(MeshInfo, DiskAndCylinderBoundaries) {
  const MeshInfo disk = mesh_info(grid(4, 3, false, false));
  EXPECT_EQ(disk.boundary_loops, 1);
  EXPECT_EQ(disk.boundary_edges, 2 * (4 + 3));
  EXPECT_EQ(disk.euler_characteristic, 1);
  EXPECT_EQ(disk.genus, 0);
  EXPECT_NEAR(disk.surface_area, 12.0, 1e-12);
  expect_clean(disk);
  const MeshInfo cylinder = mesh_info(grid(6, 3, true, false));
  EXPECT_EQ(cylinder.boundary_loops, 2);
  EXPECT_EQ(cylinder.boundary_edges, 12);
  EXPECT_EQ(cylinder.euler_characteristic, 0);
  EXPECT_EQ(cylinder.genus, 0);
  expect_clean(cylinder);
}

// A hole's perimeter is the length of its boundary in mean edge lengths; a stray triangle on a
// non-manifold edge leaves a walk that does not close (a spur) and no hole, and chi is unchanged by it.
TEST(MeshInfo, HolePerimetersAndSpurs) {
  const Mesh torus = grid(12, 8, true, true);
  const MeshInfo closed = mesh_info(torus);
  EXPECT_TRUE(closed.loop_perimeters.empty());
  EXPECT_TRUE(closed.spur_lengths.empty());
  // One triangle out: a hole as long as its three edges.
  Mesh holed = torus;
  holed.F = torus.F.bottomRows(torus.F.rows() - 1);
  const MeshInfo h = mesh_info(holed);
  double perimeter = 0;
  for (int k = 0; k < 3; ++k) perimeter += (torus.V.row(torus.F(0, k)) - torus.V.row(torus.F(0, (k + 1) % 3))).norm();
  ASSERT_EQ(h.loop_perimeters.size(), 1u);
  EXPECT_NEAR(h.loop_perimeters[0], perimeter / h.mean_edge_length, 1e-12);
  EXPECT_EQ(pinholes(h, h.loop_perimeters[0]), 1);
  EXPECT_EQ(pinholes(h, 0.99 * h.loop_perimeters[0]), 0);
  EXPECT_EQ(h.euler_characteristic, closed.euler_characteristic - 1);
  // A stray triangle on edge (a, b) of face 5: two boundary edges that do not close.
  const int a = torus.F(5, 0), b = torus.F(5, 1), n = static_cast<int>(torus.V.rows());
  const Mesh spur = test::with_fin(torus, 5, test::edge_midpoint(torus, 5) + Eigen::RowVector3d(0, 0, 0.3));
  const MeshInfo s = mesh_info(spur);
  EXPECT_EQ(s.non_manifold_edges, 1);
  EXPECT_EQ(s.boundary_loops, 1);
  EXPECT_TRUE(s.loop_perimeters.empty());
  ASSERT_EQ(s.spur_lengths.size(), 1u);
  EXPECT_NEAR(s.spur_lengths[0], ((spur.V.row(a) - spur.V.row(n)).norm() + (spur.V.row(b) - spur.V.row(n)).norm()) / s.mean_edge_length, 1e-12);
  EXPECT_EQ(spurs(s, 6.0), 1);
  EXPECT_EQ(s.euler_characteristic, closed.euler_characteristic);
  // A disk's rim is one simple loop: 4 sides of 4 unit edges.
  const MeshInfo disk = mesh_info(grid(4, 4, false, false));
  ASSERT_EQ(disk.loop_perimeters.size(), 1u);
  EXPECT_NEAR(disk.loop_perimeters[0], 16.0 / disk.mean_edge_length, 1e-12);
}

TEST(MeshInfo, TwoDisjointTrianglesAreTwoComponentsWithTwoLoops) {
  const MeshInfo info = mesh_info(
      make_mesh({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}}, {{0, 1, 2}, {3, 4, 5}}));
  EXPECT_EQ(info.connected_components, 2);
  EXPECT_EQ(info.boundary_loops, 2);
  EXPECT_EQ(info.boundary_edges, 6);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.genus, 0);
  EXPECT_NEAR(info.surface_area, 1.0, 1e-15);
  expect_clean(info);
}

TEST(MeshInfo, BowtieHasOneNonManifoldVertexAndTwoLoops) {
  const MeshInfo info =
      mesh_info(make_mesh({{0, 0, 0}, {1, 1, 0}, {-1, 1, 0}, {1, -1, 0}, {-1, -1, 0}}, {{0, 1, 2}, {0, 4, 3}}));
  EXPECT_EQ(info.non_manifold_vertices, 1);
  EXPECT_EQ(info.non_manifold_edges, 0);
  EXPECT_EQ(info.connected_components, 1);
  EXPECT_EQ(info.boundary_loops, 2);
}

TEST(MeshInfo, ThreeTrianglesOnOneEdgeMakeOneNonManifoldEdge) {
  const MeshInfo info = mesh_info(make_mesh({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                                            {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_EQ(info.non_manifold_edges, 1);
  EXPECT_EQ(info.non_manifold_vertices, 0);  // each end of the edge is still one (branching) fan
  EXPECT_EQ(info.edges, 7);
  EXPECT_EQ(info.boundary_edges, 6);
}

TEST(MeshInfo, CountsDegenerateFacesWithoutDroppingThem) {
  // A zero-area face (collinear corners), a repeated corner, and a tiny but perfectly good triangle.
  const MeshInfo info = mesh_info(make_mesh({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1e-9, 0, 5}, {0, 1e-9, 5}, {0, 0, 5}},
                                            {{0, 1, 2}, {0, 0, 3}, {0, 1, 3}, {6, 4, 5}}));
  EXPECT_EQ(info.faces, 4);
  EXPECT_EQ(info.degenerate_faces, 2);
  EXPECT_NEAR(info.surface_area, 0.5 + 0.5e-18, 1e-15);
}

TEST(MeshInfo, UnreferencedVerticesAreCountedButNotInTheTopology) {
  Mesh m = tetrahedron();
  m.V.conservativeResize(6, 3);
  m.V.row(4) << 10, -2, 0.5;
  m.V.row(5) << 0.5, 0.5, 0.5;
  const MeshInfo info = mesh_info(m);
  EXPECT_EQ(info.vertices, 6);
  EXPECT_EQ(info.unreferenced_vertices, 2);
  EXPECT_EQ(info.connected_components, 1);
  EXPECT_EQ(info.euler_characteristic, 2);
  EXPECT_EQ(info.genus, 0);
  EXPECT_EQ(info.bbox_max[0], 10);  // the box covers every vertex as loaded
  EXPECT_EQ(info.bbox_min[1], -2);
}

TEST(MeshInfo, InvariantUnderVertexRenumbering) {
  const Mesh m = grid(6, 4, true, false);
  std::vector<int> perm(static_cast<std::size_t>(m.num_vertices()));
  std::iota(perm.begin(), perm.end(), 0);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
  Mesh p = m;
  for (int i = 0; i < m.num_vertices(); ++i) p.V.row(perm[static_cast<std::size_t>(i)]) = m.V.row(i);
  for (int f = 0; f < m.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) p.F(f, k) = perm[static_cast<std::size_t>(m.F(f, k))];
  EXPECT_EQ(to_json(mesh_info(p)).dump(), to_json(mesh_info(m)).dump());
}

TEST(MeshInfo, JsonHasEveryField) {
  const MeshInfo info = mesh_info(tetrahedron());
  const nlohmann::json j = to_json(info);
  EXPECT_EQ(j.at("vertices"), 4);
  EXPECT_EQ(j.at("edges"), 6);
  EXPECT_EQ(j.at("euler_characteristic"), 2);
  EXPECT_EQ(j.at("genus"), 0.0);
  EXPECT_EQ(j.at("bbox_max"), nlohmann::json::array({1.0, 1.0, 1.0}));
  for (const char* key : {"faces", "connected_components", "boundary_loops", "boundary_edges", "loop_perimeters", "spur_lengths", "non_manifold_edges",
                          "non_manifold_vertices", "degenerate_faces", "inward_faces", "seam_vertices", "unreferenced_vertices", "surface_area",
                          "mean_edge_length", "bbox_min"})
    EXPECT_TRUE(j.contains(key)) << key;
}

TEST(MeshInfo, RejectsOutOfRangeFaces) {
  Mesh m = tetrahedron();
  m.F(2, 1) = 4;
  EXPECT_THROW(mesh_info(m), InvalidInputError);
}

TEST(MeshInfo, FaustRegistrationsAreClosedSpheres) {
  const std::filesystem::path dir = std::filesystem::path(REODESIC_DATA_DIR) / "faust" / "meshes";
  if (!std::filesystem::exists(dir / "tr_reg_000.ply")) GTEST_SKIP() << "no FAUST data";
  const MeshInfo info = mesh_info(read_mesh(dir / "tr_reg_000.ply"));
  EXPECT_EQ(info.vertices, 6890);
  EXPECT_EQ(info.faces, 13776);
  EXPECT_EQ(2 * info.edges, 3 * info.faces);  // closed triangle mesh: every edge on two faces
  EXPECT_EQ(info.boundary_loops, 0);
  EXPECT_EQ(info.genus, 0);
  EXPECT_EQ(info.connected_components, 1);
  EXPECT_EQ(info.non_manifold_edges, 0);
}

}  // namespace
}  // namespace reodesic
