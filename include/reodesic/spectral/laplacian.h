#pragma once
// The cotangent Laplace-Beltrami operator of the paper's Eq. (5) and the lumped (one-third) area
// matrix of Eq. (6).
#include <Eigen/Sparse>

#include "reodesic/core/mesh.h"

namespace reodesic {

// #V by #V cotangent matrix L, positive semi-definite convention:
//   L_ij = -w_ij for an edge (i,j), L_ii = sum_j w_ij, w_ij = (cot alpha_ij + cot beta_ij) / 2.
// Rows sum to 0. Degenerate triangles are guarded: each cotangent is clamped to [-1e5, 1e5] and a
// zero-area triangle contributes nothing (no NaN ever). Non-manifold edges simply sum the
// contributions of all their triangles; boundary edges have one. Unreferenced vertices get an empty row.
Eigen::SparseMatrix<double> cotan_laplacian(const Mesh& mesh);

// #V lumped masses A_ii: one third of the areas of the triangles around vertex i (Eq. 6), floored at
// a tiny positive value (1e-12 times the mean mass) so that A stays invertible for unreferenced
// vertices and degenerate fans. Sums to the surface area (up to that floor).
Eigen::VectorXd lumped_mass(const Mesh& mesh);

}  // namespace reodesic
