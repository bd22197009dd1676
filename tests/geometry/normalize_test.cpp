// Unit-area normalisation (METHOD-NOTES "Scale").
#include "reodesic/geometry/normalize.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "reodesic/core/errors.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

Eigen::RowVector3d area_centroid(const Mesh& m) {
  Eigen::RowVector3d c = Eigen::RowVector3d::Zero();
  double a = 0.0;
  for (int f = 0; f < m.num_faces(); ++f) {
    const Eigen::RowVector3d p = m.V.row(m.F(f, 0)), q = m.V.row(m.F(f, 1)), r = m.V.row(m.F(f, 2));
    const double af = 0.5 * (q - p).cross(r - p).norm();
    c += af * (p + q + r) / 3.0;
    a += af;
  }
  return c / a;
}

TEST(SurfaceArea, GridAndSphere) {
  // 10 by 7 vertices of spacing 0.5: a 4.5 by 3 rectangle.
  EXPECT_NEAR(surface_area(grid(10, 7, 0.5)), 4.5 * 3.0, 1e-12);
  // An inscribed polyhedron has a little less area than the sphere, converging to 4 pi.
  const double a4 = surface_area(icosphere(4));
  EXPECT_LT(a4, 4.0 * M_PI);
  EXPECT_GT(a4, 0.995 * 4.0 * M_PI);
}

TEST(NormalizeUnitArea, UnitAreaAndCentred) {
  Mesh m = grid(9, 5, 2.0);
  m.V.rowwise() += Eigen::RowVector3d(3.0, -1.0, 7.0);
  const NormalizedMesh nm = normalize_unit_area(m);
  EXPECT_NEAR(surface_area(nm.mesh), 1.0, 1e-12);
  EXPECT_NEAR(nm.scale, std::sqrt(16.0 * 8.0), 1e-12);
  // The rectangle's centre.
  EXPECT_LT((nm.centroid - Eigen::RowVector3d(3.0 + 8.0, -1.0 + 4.0, 7.0)).norm(), 1e-12);
  EXPECT_LT(area_centroid(nm.mesh).norm(), 1e-12);
  // Input lengths are recovered as normalised length * scale.
  const double input_edge = (m.V.row(1) - m.V.row(0)).norm();
  const double norm_edge = (nm.mesh.V.row(1) - nm.mesh.V.row(0)).norm();
  EXPECT_NEAR(norm_edge * nm.scale, input_edge, 1e-12);
  EXPECT_EQ(nm.mesh.F, m.F);
}

TEST(NormalizeUnitArea, CentroidIsAreaWeightedNotVertexMean) {
  // A big triangle and a small one far away: the small one has as many vertices but little area.
  Mesh m;
  m.V.resize(6, 3);
  m.V << 0, 0, 0, 3, 0, 0, 0, 3, 0,  //
      10, 0, 0, 11, 0, 0, 10, 1, 0;
  m.F.resize(2, 3);
  m.F << 0, 1, 2, 3, 4, 5;
  const NormalizedMesh nm = normalize_unit_area(m);
  const double a1 = 4.5, a2 = 0.5;
  const Eigen::RowVector3d c1(1, 1, 0), c2(31.0 / 3.0, 1.0 / 3.0, 0);
  EXPECT_LT((nm.centroid - (a1 * c1 + a2 * c2) / (a1 + a2)).norm(), 1e-12);
  EXPECT_GT((nm.centroid - m.V.colwise().mean()).norm(), 1.0);
}

TEST(NormalizeUnitArea, RigidMotionAndScaleOnlyMoveTheResultRigidly) {
  const Mesh m = icosphere(2);
  Mesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  moved.V = (3.5 * m.V * R.transpose()).rowwise() + Eigen::RowVector3d(-4, 5, 6);
  const NormalizedMesh a = normalize_unit_area(m), b = normalize_unit_area(moved);
  EXPECT_NEAR(b.scale / a.scale, 3.5, 1e-12);
  // Normalised shapes agree up to the rotation R.
  EXPECT_LT((b.mesh.V - a.mesh.V * R.transpose()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(NormalizeUnitArea, RejectsZeroAndNonFiniteArea) {
  Mesh flat;
  flat.V.resize(3, 3);
  flat.V << 0, 0, 0, 1, 1, 1, 2, 2, 2;  // collinear
  flat.F.resize(1, 3);
  flat.F << 0, 1, 2;
  EXPECT_THROW(normalize_unit_area(flat), InvalidInputError);
  try {
    normalize_unit_area(flat);
  } catch (const InvalidInputError& e) {
    EXPECT_STREQ(e.what(), "the surface has no area (all 1 faces are degenerate)");
  }
  Mesh nan = grid(3, 3);
  nan.V(4, 0) = std::nan("");
  EXPECT_THROW(normalize_unit_area(nan), InvalidInputError);
  Mesh bad = grid(3, 3);
  bad.F(0, 0) = 99;
  EXPECT_THROW(normalize_unit_area(bad), InvalidInputError);
  Mesh empty;
  empty.V.resize(0, 3);
  empty.F.resize(0, 3);
  EXPECT_THROW(normalize_unit_area(empty), InvalidInputError);
}

}  // namespace
}  // namespace reodesic
