// Cotangent Laplacian (Eq. 5) and lumped mass (Eq. 6).
#include "reodesic/spectral/laplacian.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/shapes/procedural.h"

namespace reodesic {
namespace {

double max_abs(const Eigen::SparseMatrix<double>& M) {
  double m = 0.0;
  for (int k = 0; k < M.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}

bool all_finite(const Eigen::SparseMatrix<double>& M) {
  for (int k = 0; k < M.outerSize(); ++k)
    for (Eigen::SparseMatrix<double>::InnerIterator it(M, k); it; ++it)
      if (!std::isfinite(it.value())) return false;
  return true;
}

TEST(CotanLaplacian, SymmetricRowsSumToZeroAndPsd) {
  const Mesh m = icosphere(3);
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  ASSERT_EQ(L.rows(), m.num_vertices());
  const Eigen::SparseMatrix<double> Lt = L.transpose();
  EXPECT_EQ(max_abs(L - Lt), 0.0);  // assembled symmetric, bit for bit
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(m.num_vertices());
  EXPECT_LT((L * ones).cwiseAbs().maxCoeff(), 1e-12 * max_abs(L));
  // PSD convention: positive diagonal, x^T L x >= 0 (the Dirichlet energy) for random x.
  EXPECT_GT(L.diagonal().minCoeff(), 0.0);
  std::mt19937 rng(3);
  std::normal_distribution<double> gauss;
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd x(m.num_vertices());
    for (auto& xi : x) xi = gauss(rng);
    EXPECT_GT(x.dot(L * x), 0.0);
  }
}

TEST(CotanLaplacian, KnownWeightsOnFlatGrid) {
  // Right isosceles triangles: the legs face a 45 degree angle (cot 1) in each of their triangles,
  // the hypotenuse faces two right angles (cot 0). Interior leg: w = (1 + 1) / 2 = 1; boundary leg: 1/2.
  const Mesh m = grid(5, 5);
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  const int c = 2 * 5 + 2;  // centre vertex (2, 2), i + j even: eight neighbours
  EXPECT_NEAR(L.coeff(c, c + 1), -1.0, 1e-12);
  EXPECT_NEAR(L.coeff(c, c + 5), -1.0, 1e-12);
  EXPECT_NEAR(L.coeff(c, c + 6), 0.0, 1e-12);  // diagonal edge
  EXPECT_NEAR(L.coeff(c, c), 4.0, 1e-12);
  EXPECT_NEAR(L.coeff(0, 1), -0.5, 1e-12);  // boundary edge, one triangle
  // A linear function is harmonic at interior vertices (cotan weights reproduce linear functions).
  Eigen::VectorXd f = m.V.col(0) * 0.3 - m.V.col(1) * 1.7;
  const Eigen::VectorXd Lf = L * f;
  for (int j = 1; j < 4; ++j)
    for (int i = 1; i < 4; ++i) EXPECT_NEAR(Lf[j * 5 + i], 0.0, 1e-12);
}

TEST(CotanLaplacian, DirichletEnergyOfCoordinateIsArea) {
  // For a closed surface, sum_k x_k^T L x_k = 2 * area (the coordinate functions' gradient norms sum
  // to 2 at each point of a surface): independent check of the cotangent formula.
  const Mesh m = icosphere(3);
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  double energy = 0.0;
  for (int k = 0; k < 3; ++k) energy += m.V.col(k).dot(L * m.V.col(k));
  EXPECT_NEAR(energy, 2.0 * surface_area(m), 1e-10);
}

TEST(LumpedMass, SumsToAreaAndIsOneThirdOfFan) {
  const Mesh m = icosphere(3);
  const Eigen::VectorXd A = lumped_mass(m);
  EXPECT_NEAR(A.sum(), surface_area(m), 1e-12);
  EXPECT_GT(A.minCoeff(), 0.0);
  const Mesh g = grid(3, 3);  // unit right triangles of area 1/2
  const Eigen::VectorXd Ag = lumped_mass(g);
  EXPECT_NEAR(Ag[4], 8 * 0.5 / 3.0, 1e-12);  // centre vertex (i + j even) touches all 8 triangles
  EXPECT_NEAR(Ag[0], 2 * 0.5 / 3.0, 1e-12);  // corner (0, 0) touches the two of its cell
  EXPECT_NEAR(Ag[2], 2 * 0.5 / 3.0, 1e-12);  // corner (2, 0) too: i + j even, the diagonal is there
  EXPECT_NEAR(Ag.sum(), 4.0, 1e-12);
  EXPECT_NEAR(lumped_mass(grid(4, 3))[3], 0.5 / 3.0, 1e-12);  // corner (3, 0), i + j odd: one triangle
}

TEST(CotanLaplacian, DegenerateTrianglesGiveFiniteOperators) {
  // A fan of a 4 by 4 grid plus: a zero-area (collinear) triangle, a needle with a near-zero angle, a
  // triangle with a repeated corner, and an unreferenced vertex.
  Mesh m = grid(4, 4);
  const int n0 = m.num_vertices();
  m.V.conservativeResize(n0 + 3, 3);
  m.V.row(n0) << 1.5, 0.0, 0.0;        // on the boundary edge (1,0)-(2,0): collinear with it
  m.V.row(n0 + 1) << 1.5, -1e-13, 0.0;  // needle
  m.V.row(n0 + 2) << 50.0, 50.0, 50.0;  // unreferenced
  m.F.conservativeResize(m.num_faces() + 3, 3);
  const int f0 = m.num_faces() - 3;
  m.F.row(f0) << 1, n0, 2;
  m.F.row(f0 + 1) << 1, n0 + 1, 2;
  m.F.row(f0 + 2) << 5, 5, 6;
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  const Eigen::VectorXd A = lumped_mass(m);
  EXPECT_TRUE(all_finite(L));
  EXPECT_TRUE(A.allFinite());
  EXPECT_GT(A.minCoeff(), 0.0);
  EXPECT_LE(max_abs(L), 1e5 + 10.0);  // the clamp bounds every weight
  const Eigen::VectorXd ones = Eigen::VectorXd::Ones(m.num_vertices());
  EXPECT_LT((L * ones).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(max_abs(L - Eigen::SparseMatrix<double>(L.transpose())), 0.0);
  // The unreferenced vertex has an empty row and the floor mass; the zero-area vertex has no row.
  EXPECT_EQ(L.coeff(n0 + 2, n0 + 2), 0.0);
  EXPECT_EQ(L.coeff(n0, n0), 0.0);
  EXPECT_LT(A[n0 + 2], 1e-10);
  EXPECT_NEAR(A.sum(), surface_area(m), 1e-9);
}

// A vertex moved onto the middle of an edge, as mesh tools leave them, makes a triangle whose area is
// zero but for rounding. It contributes nothing, as an exactly collinear one does: the operator is
// the one without that face, where its cotangents of +-1e5 would have tied the vertex to the edge.
TEST(CotanLaplacian, ASliverZeroButForRoundingContributesNothing) {
  Mesh m = grid(4, 4);
  const int n0 = m.num_vertices();
  Mesh without = m;
  without.V.conservativeResize(n0 + 1, 3);
  const Eigen::RowVector3d a(0.1, 0.3, 0.7), b(1.3, 0.4, 0.2);
  without.V.row(n0) = 0.5 * (a + b);
  ASSERT_GT((a - without.V.row(n0)).cross(b - without.V.row(n0)).norm(), 0.0);  // not exactly collinear
  m = without;
  m.V.conservativeResize(n0 + 3, 3);
  m.V.row(n0 + 1) = a;
  m.V.row(n0 + 2) = b;
  without.V = m.V;
  m.F.conservativeResize(m.num_faces() + 1, 3);
  m.F.row(m.num_faces() - 1) << n0 + 1, n0, n0 + 2;
  EXPECT_EQ(max_abs(cotan_laplacian(m) - cotan_laplacian(without)), 0.0);
}

TEST(CotanLaplacian, NonManifoldEdgeSumsAllTriangles) {
  // Three triangles on one edge (0,1): its weight is the sum of the three halves of cotangents.
  Mesh m;
  m.V.resize(5, 3);
  m.V << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  m.F.resize(3, 3);
  m.F << 0, 1, 2, 1, 0, 3, 0, 1, 4;
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  // Each apex at distance 1 from the edge midpoint: cot = (0.5^2 ... ) = (-0.25 + 1) / 1 = 0.75.
  EXPECT_NEAR(L.coeff(0, 1), -3 * 0.5 * 0.75, 1e-12);
}

TEST(CotanLaplacian, RejectsBadInput) {
  Mesh m = grid(3, 3);
  m.F(2, 1) = -1;
  EXPECT_THROW(cotan_laplacian(m), InvalidInputError);
  EXPECT_THROW(lumped_mass(m), InvalidInputError);
  Mesh nan = grid(3, 3);
  nan.V(0, 2) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(cotan_laplacian(nan), InvalidInputError);
}

}  // namespace
}  // namespace reodesic
