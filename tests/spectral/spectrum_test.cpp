// Laplacian spectrum (Eq. 6, Section 4.4), heat kernel and HKS (Section 4.8).
#include "reodesic/spectral/spectrum.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/geometry/normalize.h"
#include "reodesic/io/mesh_io.h"
#include "reodesic/shapes/procedural.h"
#include "reodesic/spectral/laplacian.h"
#include "../match/test_shapes.h"

namespace reodesic {
namespace {

Spectrum spectrum_of(const Mesh& m, const SpectrumOptions& opt = {}) {
  return laplacian_spectrum(cotan_laplacian(m), lumped_mass(m), opt);
}

// The unit sphere at subdivision 5 (10242 vertices), solved once for the whole file.
const Mesh& sphere5() {
  static const Mesh m = icosphere(5);
  return m;
}
const Spectrum& sphere5_spectrum() {
  static const Spectrum s = spectrum_of(sphere5());
  return s;
}

// An icosphere pushed out of every symmetry, so that its eigenvalues are simple.
Mesh bumpy(int subdivisions) {
  Mesh m = icosphere(subdivisions);
  for (int i = 0; i < m.num_vertices(); ++i) {
    const double x = m.V(i, 0), y = m.V(i, 1), z = m.V(i, 2);
    m.V.row(i) *= 1.0 + 0.3 * x + 0.2 * y * y + 0.15 * x * y * z + 0.1 * z * z * z;
  }
  m.V.col(2) *= 1.4;
  return m;
}

Mesh permuted(const Mesh& m, std::vector<int>& perm_new_to_old) {
  const int n = m.num_vertices();
  perm_new_to_old.resize(n);
  std::iota(perm_new_to_old.begin(), perm_new_to_old.end(), 0);
  std::mt19937 rng(11);
  std::shuffle(perm_new_to_old.begin(), perm_new_to_old.end(), rng);
  std::vector<int> old_to_new(n);
  for (int i = 0; i < n; ++i) old_to_new[perm_new_to_old[i]] = i;
  Mesh p;
  p.V.resize(n, 3);
  for (int i = 0; i < n; ++i) p.V.row(i) = m.V.row(perm_new_to_old[i]);
  // Faces re-ordered and their corners rotated too (orientation kept).
  std::vector<int> face_order(m.num_faces());
  std::iota(face_order.begin(), face_order.end(), 0);
  std::shuffle(face_order.begin(), face_order.end(), rng);
  p.F.resize(m.num_faces(), 3);
  for (int f = 0; f < m.num_faces(); ++f) {
    const int g = face_order[f], r = f % 3;
    for (int c = 0; c < 3; ++c) p.F(f, c) = old_to_new[m.F(g, (c + r) % 3)];
  }
  return p;
}

TEST(LaplacianSpectrum, UnitSphereEigenvaluesAreLTimesLPlusOne) {
  // Spherical harmonics: lambda = l (l + 1) with multiplicity 2 l + 1, i.e. 2 (x3), 6 (x5), 12 (x7).
  const Spectrum& s = sphere5_spectrum();
  ASSERT_EQ(s.values.size(), 15);
  for (int i = 0; i < 15; ++i) {
    const double expected = i < 3 ? 2.0 : i < 8 ? 6.0 : 12.0;
    EXPECT_NEAR(s.values[i], expected, 0.01 * expected) << "eigenvalue " << i;
  }
  for (int i = 1; i < 15; ++i) EXPECT_LE(s.values[i - 1], s.values[i]);
}

TEST(LaplacianSpectrum, RepeatedEigenvaluesAreAllFound) {
  // The exactly 7-fold l = 3 eigenvalue (split 3 + 4 by the icosahedral symmetry) is where a Krylov
  // solver can miss a copy and return l = 4 (about 20) as the 15th value.
  for (int sub : {3, 4}) {
    const Spectrum s = spectrum_of(icosphere(sub));
    EXPECT_NEAR(s.values[14], 12.0, 0.02 * 12.0) << "subdivision " << sub;
    EXPECT_NEAR(s.values[8], 12.0, 0.02 * 12.0) << "subdivision " << sub;
  }
}

TEST(LaplacianSpectrum, EigenvectorsAreAOrthonormalAndSolveTheProblem) {
  const Mesh& m = sphere5();
  const Spectrum& s = sphere5_spectrum();
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  const Eigen::VectorXd A = lumped_mass(m);
  const Eigen::MatrixXd gram = s.vectors.transpose() * A.asDiagonal() * s.vectors;
  EXPECT_LT((gram - Eigen::MatrixXd::Identity(15, 15)).cwiseAbs().maxCoeff(), 1e-8);
  // Residual of L phi = lambda A phi, relative to |L phi|.
  for (int c = 0; c < 15; ++c) {
    const Eigen::VectorXd r = L * s.vectors.col(c) - s.values[c] * A.cwiseProduct(s.vectors.col(c));
    EXPECT_LT(r.norm(), 1e-6 * (L * s.vectors.col(c)).norm()) << "pair " << c;
  }
  // Orthogonal to the constant zero mode.
  EXPECT_LT((s.vectors.transpose() * A).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(LaplacianSpectrum, UnitAreaNormalisationScalesEigenvaluesByArea) {
  // Lengths divided by sqrt(area) multiply eigenvalues by the area (4 pi for the sphere): a scaled,
  // rotated, translated copy gives the same normalised spectrum.
  const Mesh m = bumpy(3);
  Mesh moved = m;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(2.1, Eigen::Vector3d(-1, 0.5, 2).normalized()).toRotationMatrix();
  moved.V = (7.25 * m.V * R.transpose()).rowwise() + Eigen::RowVector3d(10, -20, 3);
  const Spectrum raw = spectrum_of(m);
  const Spectrum a = spectrum_of(normalize_unit_area(m).mesh);
  const Spectrum b = spectrum_of(normalize_unit_area(moved).mesh);
  const double area = surface_area(m);
  for (int i = 0; i < 15; ++i) {
    EXPECT_NEAR(a.values[i], raw.values[i] * area, 1e-8 * a.values[i]);
    EXPECT_NEAR(b.values[i], a.values[i], 1e-8 * a.values[i]);
  }
  // Eigenfunctions agree too (simple eigenvalues, sign fixed by the solver).
  EXPECT_LT((a.vectors - b.vectors).cwiseAbs().maxCoeff(), 1e-6 * a.vectors.cwiseAbs().maxCoeff());
}

TEST(LaplacianSpectrum, VertexOrderDoesNotMatter) {
  const Mesh m = normalize_unit_area(bumpy(3)).mesh;
  std::vector<int> perm;
  const Mesh p = permuted(m, perm);
  const Spectrum a = spectrum_of(m), b = spectrum_of(p);
  for (int i = 0; i < 15; ++i) EXPECT_NEAR(a.values[i], b.values[i], 1e-8 * a.values[i]);
  const std::vector<double> times = default_heat_times(a);
  const Eigen::VectorXd ha = heat_kernel_signature(a, times), hb = heat_kernel_signature(b, times);
  for (int i = 0; i < p.num_vertices(); ++i) {
    ASSERT_NEAR(hb[i], ha[perm[i]], 1e-7) << "vertex " << i;
    for (int c = 0; c < 15; ++c) ASSERT_NEAR(b.vectors(i, c), a.vectors(perm[i], c), 1e-6);
  }
}

TEST(LaplacianSpectrum, TwoComponentsDropBothZeroModes) {
  // A unit sphere and a sphere of radius 1/2 (eigenvalues 4 l (l + 1)), plus an unreferenced vertex.
  const Mesh a = icosphere(3);
  const int na = a.num_vertices();
  Mesh m;
  m.V.resize(2 * na + 1, 3);
  m.V.topRows(na) = a.V;
  m.V.middleRows(na, na) = (0.5 * a.V).rowwise() + Eigen::RowVector3d(5, 0, 0);
  m.V.row(2 * na) << -9, -9, -9;
  m.F.resize(2 * a.num_faces(), 3);
  m.F.topRows(a.num_faces()) = a.F;
  m.F.bottomRows(a.num_faces()) = a.F.array() + na;
  const Spectrum s = spectrum_of(m);
  ASSERT_EQ(s.values.size(), 15);
  EXPECT_GT(s.values.minCoeff(), 1.0);
  // Union of the two spectra: 2 (x3), 6 (x5), 8 (x3), 12 (x4 of 7); 2% at this resolution.
  const double expected[15] = {2, 2, 2, 6, 6, 6, 6, 6, 8, 8, 8, 12, 12, 12, 12};
  for (int i = 0; i < 15; ++i) EXPECT_NEAR(s.values[i], expected[i], 0.02 * expected[i]) << i;
  // Each eigenfunction lives on one sphere; the 8s on the small one. Nothing at the stray vertex.
  for (int c = 0; c < 15; ++c) {
    const double big = s.vectors.topRows(na).col(c).norm();
    const double small = s.vectors.middleRows(na, na).col(c).norm();
    EXPECT_LT(std::min(big, small), 1e-6 * std::max(big, small)) << c;
    if (c >= 8 && c < 11) {
      EXPECT_GT(small, big);
    }
    EXPECT_EQ(s.vectors(2 * na, c), 0.0);
  }
}

TEST(LaplacianSpectrum, SmallMeshUsesDenseSolveWithSameContract) {
  // 162 vertices: solved densely; still 15 positive, ascending, A-orthonormal pairs near l (l + 1).
  const Mesh m = icosphere(2);
  const Spectrum s = spectrum_of(m);
  const Eigen::VectorXd A = lumped_mass(m);
  EXPECT_LT((s.vectors.transpose() * A.asDiagonal() * s.vectors - Eigen::MatrixXd::Identity(15, 15))
                .cwiseAbs()
                .maxCoeff(),
            1e-10);
  // Coarse: 162 vertices put l = 3 about 6 % low (measured 11.32 and 11.34).
  for (int i = 0; i < 15; ++i) {
    const double expected = i < 3 ? 2.0 : i < 8 ? 6.0 : 12.0;
    EXPECT_NEAR(s.values[i], expected, 0.07 * expected) << "eigenvalue " << i;
  }
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  for (int c = 0; c < 15; ++c) {
    const Eigen::VectorXd r = L * s.vectors.col(c) - s.values[c] * A.cwiseProduct(s.vectors.col(c));
    EXPECT_LT(r.norm(), 1e-9 * (L * s.vectors.col(c)).norm()) << "pair " << c;
  }
}

TEST(LaplacianSpectrum, ErrorsAreNamed) {
  const Mesh m = icosphere(3);
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  const Eigen::VectorXd A = lumped_mass(m);
  SpectrumOptions too_many;
  too_many.num_eigenpairs = m.num_vertices();
  EXPECT_THROW(laplacian_spectrum(L, A, too_many), InvalidInputError);
  SpectrumOptions zero_shift;
  zero_shift.shift = 0.0;
  EXPECT_THROW(laplacian_spectrum(L, A, zero_shift), InvalidInputError);
  SpectrumOptions hopeless;  // one restart and an unreachable tolerance: must report, not return junk
  hopeless.max_iterations = 1;
  hopeless.tolerance = 1e-30;
  EXPECT_THROW(laplacian_spectrum(L, A, hopeless), SolverError);
}

TEST(LaplacianSpectrum, RealScapeMesh) {
  // A real scan (12.5K vertices, unit area after normalisation): the contract holds off the sphere.
  const std::filesystem::path path = REODESIC_DATA_DIR "/scape/meshes/mesh000.off";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  const Mesh m = normalize_unit_area(read_mesh(path)).mesh;
  const Eigen::SparseMatrix<double> L = cotan_laplacian(m);
  const Eigen::VectorXd A = lumped_mass(m);
  const Spectrum s = laplacian_spectrum(L, A);
  ASSERT_EQ(s.values.size(), 15);
  EXPECT_GT(s.values[0], 1.0);  // no zero mode left: lambda_1 of a unit-area body is O(10)
  for (int i = 1; i < 15; ++i) EXPECT_LE(s.values[i - 1], s.values[i]);
  EXPECT_LT((s.vectors.transpose() * A.asDiagonal() * s.vectors - Eigen::MatrixXd::Identity(15, 15))
                .cwiseAbs()
                .maxCoeff(),
            1e-8);
  for (int c = 0; c < 15; ++c) {
    const Eigen::VectorXd r = L * s.vectors.col(c) - s.values[c] * A.cwiseProduct(s.vectors.col(c));
    EXPECT_LT(r.norm(), 1e-6 * (L * s.vectors.col(c)).norm()) << "pair " << c;
  }
  const Eigen::VectorXd f = heat_kernel_signature(s, default_heat_times(s));
  EXPECT_DOUBLE_EQ(f.maxCoeff(), 1.0);
  EXPECT_GE(f.minCoeff(), 0.0);
}

TEST(HeatKernel, MatchesTheSphereAdditionTheorem) {
  // On the unit sphere sum_m Y_lm(p) Y_lm(r) = (2l + 1) / (4 pi) P_l(p . r), so with l = 1..3 (the 15
  // eigenpairs) k_t(p, r) = sum_l exp(-t l (l + 1)) (2l + 1) / (4 pi) P_l(cos gamma).
  const Mesh& m = sphere5();
  const Spectrum& s = sphere5_spectrum();
  auto analytic = [](double t, double x) {
    const double P[4] = {1.0, x, 0.5 * (3 * x * x - 1), 0.5 * (5 * x * x * x - 3 * x)};
    double k = 0.0;
    for (int l = 1; l <= 3; ++l) k += std::exp(-t * l * (l + 1)) * (2 * l + 1) / (4 * M_PI) * P[l];
    return k;
  };
  const double t = 0.1;
  const std::vector<int> refs = {0, 17, 4000};
  const Eigen::MatrixXd cols = heat_kernel_columns(s, t, refs);
  ASSERT_EQ(cols.rows(), m.num_vertices());
  ASSERT_EQ(cols.cols(), 3);
  const double k0 = analytic(t, 1.0);
  for (int v = 0; v < m.num_vertices(); v += 97)
    for (int c = 0; c < 3; ++c) {
      const double x = m.V.row(v).dot(m.V.row(refs[c]));
      EXPECT_NEAR(cols(v, c), analytic(t, x), 0.02 * k0) << v << " " << refs[c];
      EXPECT_NEAR(heat_kernel(s, t, v, refs[c]), cols(v, c), 1e-12);
      EXPECT_NEAR(heat_kernel(s, t, refs[c], v), cols(v, c), 1e-12);  // symmetric
    }
}

TEST(HeatKernel, BlockIsTheColumnsAtSomeVertices) {
  const Spectrum& s = sphere5_spectrum();
  const std::vector<int> refs = {0, 17, 4000}, rows = {4000, 5, 5, 2500, 0};
  const Eigen::MatrixXd cols = heat_kernel_columns(s, 0.1, refs);
  const Eigen::MatrixXd block = heat_kernel_block(s, 0.1, rows, refs);
  ASSERT_EQ(block.rows(), 5);
  ASSERT_EQ(block.cols(), 3);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(block(static_cast<Eigen::Index>(i), c), cols(rows[i], c), 1e-15) << rows[i];
  EXPECT_THROW(heat_kernel_block(s, 0.1, {-1}, refs), InvalidInputError);
  EXPECT_THROW(heat_kernel_block(s, 0.1, rows, {static_cast<int>(s.vectors.rows())}), InvalidInputError);
}

TEST(HeatKernel, IntegratesToZeroWithoutTheConstantMode) {
  // Every phi_l is A-orthogonal to the constant, so sum_v A_v k_t(v, r) = 0.
  const Mesh m = bumpy(3);
  const Spectrum s = spectrum_of(m);
  const Eigen::VectorXd A = lumped_mass(m);
  const Eigen::MatrixXd cols = heat_kernel_columns(s, 0.05, {3, 300});
  EXPECT_LT(std::abs(A.dot(cols.col(0))), 1e-9 * cols.col(0).cwiseAbs().maxCoeff());
  EXPECT_LT(std::abs(A.dot(cols.col(1))), 1e-9 * cols.col(1).cwiseAbs().maxCoeff());
}

TEST(HeatKernelSignature, ConstantOnTheSphereAndNormalised) {
  const Spectrum& s = sphere5_spectrum();
  const std::vector<double> times = default_heat_times(s);
  const Eigen::VectorXd f = heat_kernel_signature(s, times);
  EXPECT_DOUBLE_EQ(f.maxCoeff(), 1.0);
  EXPECT_GT(f.minCoeff(), 0.98);  // every point of a sphere looks the same
  // On a shape without symmetry it spreads over [0, 1].
  const Spectrum b = spectrum_of(normalize_unit_area(bumpy(3)).mesh);
  const Eigen::VectorXd g = heat_kernel_signature(b, default_heat_times(b));
  EXPECT_DOUBLE_EQ(g.maxCoeff(), 1.0);
  EXPECT_GT(g.minCoeff(), 0.0);
  EXPECT_LT(g.minCoeff(), 0.8);
  EXPECT_THROW(heat_kernel_signature(b, {}), InvalidInputError);
}

// A fin two radii long (one triangle on an edge of the unit sphere) takes an eigenfunction that
// peaks at its tip: divided by the maximum, f is near 0 everywhere else and the HKS filter would
// refuse nearly every pair. The spike is cut to the 99th percentile instead; without a spike f is
// the paper's, bit for bit.
TEST(HeatKernelSignature, ALoneSpikeIsCutToThe99thPercentile) {
  const Mesh sphere = icosphere(3);
  const int tip = sphere.num_vertices();
  const Mesh fin = test::with_fin(sphere, 0, 3.0 * test::edge_midpoint(sphere, 0).normalized());
  const Spectrum s = spectrum_of(normalize_unit_area(fin).mesh);
  const std::vector<double> times = default_heat_times(s);
  const Eigen::VectorXd paper = heat_kernel_signature(s, times, 0.0), f = heat_kernel_signature(s, times);
  auto median = [](const Eigen::VectorXd& x) {
    std::vector<double> v(x.data(), x.data() + x.size());
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  Eigen::Index top = 0;
  paper.maxCoeff(&top);
  EXPECT_EQ(top, tip);
  EXPECT_LT(median(paper), 0.05);
  EXPECT_GT(median(f), 0.9);  // the sphere's points look alike again
  EXPECT_DOUBLE_EQ(f.maxCoeff(), 1.0);
  EXPECT_DOUBLE_EQ(f(tip), 1.0);
  // No spike, no change.
  const Spectrum c = spectrum_of(normalize_unit_area(bumpy(3)).mesh);
  const std::vector<double> tc = default_heat_times(c);
  EXPECT_EQ(heat_kernel_signature(c, tc), heat_kernel_signature(c, tc, 0.0));
}

TEST(DefaultHeatTimes, LogSpacedInTheLowerHalf) {
  const Spectrum& s = sphere5_spectrum();
  const std::vector<double> t = default_heat_times(s, 5, 0.5);
  ASSERT_EQ(t.size(), 5u);
  const double t_min = 4 * std::log(10.0) / s.values[14], t_max = 4 * std::log(10.0) / s.values[0];
  EXPECT_NEAR(t.front(), t_min, 1e-12 * t_min);
  EXPECT_NEAR(t.back(), std::sqrt(t_min * t_max), 1e-12 * t_max);
  for (int i = 1; i < 5; ++i) EXPECT_NEAR(t[i] / t[i - 1], t[1] / t[0], 1e-12);
  EXPECT_GT(t[1], t[0]);
  EXPECT_EQ(default_heat_times(s, 1).size(), 1u);
}

}  // namespace
}  // namespace reodesic
