// Cotangent Laplacian (Eq. 5) and lumped mass (Eq. 6).
#include "reodesic/spectral/laplacian.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "reodesic/core/errors.h"
#include "reodesic/geometry/degenerate.h"

namespace reodesic {

namespace {

// Cotangents are clamped here: a needle triangle's near-zero angle would otherwise give a weight
// large enough to swamp every other entry (and inf at an exact zero angle).
constexpr double kCotClamp = 1e5;

void check_mesh(const Mesh& mesh, const char* what) {
  if (mesh.V.cols() != 3 || mesh.F.cols() != 3)
    throw InvalidInputError(std::string(what) + ": V and F must have 3 columns");
  const int n = mesh.num_vertices();
  if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= n))
    throw InvalidInputError(std::string(what) + ": face index out of range");
  for (int f = 0; f < mesh.num_faces(); ++f)
    for (int c = 0; c < 3; ++c)
      if (!mesh.V.row(mesh.F(f, c)).allFinite())
        throw InvalidInputError(std::string(what) + ": non-finite vertex coordinate");
}

}  // namespace

Eigen::SparseMatrix<double> cotan_laplacian(const Mesh& mesh) {
  check_mesh(mesh, "cotan_laplacian");
  const int n = mesh.num_vertices();
  // Off-diagonal entries as triplets, the diagonal accumulated on the side: half the triplet buffer,
  // which matters where fresh memory is slow to touch (the benchmark VM faults at ~20 us a page).
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(static_cast<std::size_t>(mesh.num_faces()) * 6 + static_cast<std::size_t>(n));
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(n);

  for (int f = 0; f < mesh.num_faces(); ++f) {
    const int idx[3] = {mesh.F(f, 0), mesh.F(f, 1), mesh.F(f, 2)};
    const Eigen::Vector3d p[3] = {mesh.V.row(idx[0]).transpose(), mesh.V.row(idx[1]).transpose(),
                                  mesh.V.row(idx[2]).transpose()};
    // |cross| is twice the area and is the same at every corner; a zero-area triangle has no
    // well-defined angles and contributes nothing. Nor does one that is zero-area but for rounding
    // (zero_area_triangle: `reodesic info`'s "degenerate faces"): its angles of 0 and 180 degrees
    // would give cotangents of +-1e5 (the clamp below), a stiff constraint that bends the spectrum
    // (SCAPE mesh000 with 287 vertices moved onto an opposite edge: lambda_1 4.69 -> 4.84, D_grd 0.19
    // -> 1.75; NOTES.md section 66).
    const double twice_area = (p[1] - p[0]).cross(p[2] - p[0]).norm();
    if (zero_area_triangle(p[0], p[1], p[2], twice_area)) continue;
    for (int c = 0; c < 3; ++c) {
      const int j = idx[(c + 1) % 3], k = idx[(c + 2) % 3];
      // Edge (j, k) faces the angle at corner c: cot = (u . v) / |u x v| with u, v the corner's edges.
      const Eigen::Vector3d u = p[(c + 1) % 3] - p[c];
      const Eigen::Vector3d v = p[(c + 2) % 3] - p[c];
      const double cot = std::clamp(u.dot(v) / twice_area, -kCotClamp, kCotClamp);
      // Eq. (5): w_jk = (cot alpha + cot beta) / 2, one half from each triangle sharing the edge.
      const double w = 0.5 * cot;
      triplets.emplace_back(j, k, -w);
      triplets.emplace_back(k, j, -w);
      diagonal[j] += w;
      diagonal[k] += w;
    }
  }
  for (int i = 0; i < n; ++i)
    if (diagonal[i] != 0.0) triplets.emplace_back(i, i, diagonal[i]);
  Eigen::SparseMatrix<double> L(n, n);
  // Duplicates are summed: that is how interior, boundary and non-manifold edges all come out right.
  L.setFromTriplets(triplets.begin(), triplets.end());
  L.makeCompressed();
  return L;
}

Eigen::VectorXd lumped_mass(const Mesh& mesh) {
  check_mesh(mesh, "lumped_mass");
  const int n = mesh.num_vertices();
  Eigen::VectorXd mass = Eigen::VectorXd::Zero(n);
  for (int f = 0; f < mesh.num_faces(); ++f) {
    const Eigen::RowVector3d a = mesh.V.row(mesh.F(f, 0));
    const Eigen::RowVector3d e1 = mesh.V.row(mesh.F(f, 1)) - a;
    const Eigen::RowVector3d e2 = mesh.V.row(mesh.F(f, 2)) - a;
    const double area = 0.5 * e1.cross(e2).norm();
    // Eq. (6): one third of each adjacent triangle's area (barycentric cell).
    for (int c = 0; c < 3; ++c) mass[mesh.F(f, c)] += area / 3.0;
  }
  // Floor so that A stays positive definite (the shift-invert solve needs L - sigma A invertible).
  const double total = mass.sum();
  const double floor = 1e-12 * (total > 0.0 && n > 0 ? total / n : 1.0);
  mass = mass.cwiseMax(floor);
  return mass;
}

}  // namespace reodesic
