// Mirror symmetry for evaluation up to the left-right flip (eval/reflection.h).
#include "reodesic/eval/reflection.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <Eigen/Geometry>

#include "../match/test_shapes.h"
#include "reodesic/core/errors.h"
#include "reodesic/eval/evaluate.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

// An icosphere (its vertex set is symmetric under x -> -x) with two bumps mirrored through x = 0 and
// one on the plane: exactly one mirror plane, x = 0. Then moved rigidly.
Mesh one_plane_shape(const Eigen::Matrix3d& R, const Eigen::Vector3d& shift) {
  Mesh m = icosphere(4);
  const Eigen::Vector3d bumps[3] = {Eigen::Vector3d(0.6, 0.3, 0.7).normalized(), Eigen::Vector3d(-0.6, 0.3, 0.7).normalized(),
                                    Eigen::Vector3d(0, -1, 0.2).normalized()};
  const double heights[3] = {0.8, 0.8, 1.3};
  for (int v = 0; v < m.num_vertices(); ++v) {
    const Eigen::Vector3d p = m.V.row(v).transpose().normalized();
    double r = 1.0 + 0.3 * p.z() * p.z();  // no symmetry through z = 0 or y = 0 either way
    for (int k = 0; k < 3; ++k) r += heights[k] * std::exp(-(1.0 - p.dot(bumps[k])) / 0.05);
    m.V.row(v) = (R * (r * p) + shift).transpose();
  }
  return m;
}

TEST(ReflectiveSymmetry, FindsTheOnePlaneOfAMovedShape) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.9, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d shift(3, -1, 2);
  const Mesh m = one_plane_shape(R, shift);
  const Reflection r = reflective_symmetry(m);
  const Eigen::Vector3d truth_normal = R * Eigen::Vector3d::UnitX();
  EXPECT_GT(std::abs(r.normal.dot(truth_normal)), 1.0 - 1e-6);
  EXPECT_NEAR((r.point - shift).dot(truth_normal), 0.0, 1e-6);  // the plane passes through the shape's centre
  EXPECT_LT(r.residual, 1e-6);
  EXPECT_EQ(r.far_share, 0.0);
  // Every vertex goes to the vertex at its mirror position, and the map is an involution.
  ASSERT_EQ(r.map.size(), static_cast<std::size_t>(m.num_vertices()));
  for (int v = 0; v < m.num_vertices(); ++v) {
    const int w = r.map[static_cast<std::size_t>(v)];
    ASSERT_GE(w, 0);
    const Eigen::Vector3d local_v = R.transpose() * (m.V.row(v).transpose() - shift);
    const Eigen::Vector3d local_w = R.transpose() * (m.V.row(w).transpose() - shift);
    EXPECT_NEAR((local_w - Eigen::Vector3d(-local_v.x(), local_v.y(), local_v.z())).norm(), 0.0, 1e-9) << v;
    EXPECT_EQ(r.map[static_cast<std::size_t>(w)], v);
  }
}

TEST(ReflectiveSymmetry, AnAsymmetricShapeHasALargeResidual) {
  // The matcher tests' sphere with five spikes of different lengths has no mirror plane.
  const Reflection r = reflective_symmetry(test::spiky_sphere(4));
  EXPECT_GT(r.far_share, 0.01);  // 0.027: the spikes are thin
  EXPECT_THROW(reflective_symmetry(grid(1, 1)), InvalidInputError);
}

TEST(MirroredTruth, ComposesWithTheSymmetryAndDropsUnmirroredLines) {
  const std::vector<int> symmetry = {2, -1, 0, 3};
  const std::vector<std::pair<int, int>> truth = {{0, 0}, {1, 1}, {2, 2}, {5, 3}};
  const auto m = mirrored_truth(truth, symmetry);
  EXPECT_EQ(m, (std::vector<std::pair<int, int>>{{0, 2}, {2, 0}, {5, 3}}));
  EXPECT_THROW(mirrored_truth({{0, 4}}, symmetry), InvalidInputError);
}

TEST(ReflectiveSymmetry, RealPoseGivesTheLeftRightSymmetry) {
  // SCAPE mesh000 stands nearly mirror-symmetric: the symmetry moves a vertex 49 edges on average (the
  // limbs change sides) and is an involution to within half an edge.
  const std::filesystem::path path = REODESIC_DATA_DIR "/scape/meshes/mesh000.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Mesh m = read_mesh(path);
  const Reflection r = reflective_symmetry(m);
  EXPECT_LT(r.residual, 1.5);  // 0.79
  EXPECT_LT(r.far_share, 0.05);
  std::vector<std::pair<int, int>> identity, twice;
  std::vector<int> twice_map(r.map.size(), -1);
  for (int v = 0; v < m.num_vertices(); ++v) {
    identity.emplace_back(v, v);
    twice_map[static_cast<std::size_t>(v)] = r.map[static_cast<std::size_t>(r.map[static_cast<std::size_t>(v)])];
  }
  EXPECT_GT(evaluate_map(m, r.map, identity).d_grd, 30.0);   // 48.9
  EXPECT_LT(evaluate_map(m, twice_map, identity).d_grd, 1.0);  // 0.39
}

}  // namespace
}  // namespace reodesic
