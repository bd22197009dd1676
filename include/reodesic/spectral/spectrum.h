#pragma once
// The E smallest non-zero eigenpairs of L phi = lambda A phi (Eq. 6), heat kernel and heat kernel
// signature (Section 4.4, Sun et al. 2009).
#include <vector>

#include <Eigen/Core>
#include <Eigen/Sparse>

namespace reodesic {

struct SpectrumOptions {
  int num_eigenpairs = 15;  // E = 15 (Section 4.4)
  // Shift-invert shift sigma (METHOD-NOTES: small and negative, never 0 since L is singular). On a
  // unit-area shape the first non-zero eigenvalue is O(10), so -1e-3 is well clear of both.
  double shift = -1e-3;
  int max_iterations = 1000;
  double tolerance = 1e-10;
};

struct Spectrum {
  Eigen::VectorXd values;   // E eigenvalues, ascending, all > 0 (zero modes dropped)
  Eigen::MatrixXd vectors;  // #V by E eigenfunctions, A-orthonormal: phi^T A phi = I
};

// Solves with Spectra's SymGEigsShiftSolver (shift-invert, sparse LDLT of L - sigma A). A mesh with C
// connected components has C zero eigenvalues; they are computed and dropped, so `values` holds the
// E smallest strictly positive ones. Vertices whose row of L is empty (unreferenced, or only in
// zero-area triangles) are left out of the solve and their eigenfunction entries are 0. Below 300
// vertices a dense solve is used instead (same contract). Throws SolverError if Spectra does not
// converge or the factorisation fails, InvalidInputError if E >= #V (or >= the referenced vertices)
// or the shift is not negative.
Spectrum laplacian_spectrum(const Eigen::SparseMatrix<double>& L, const Eigen::VectorXd& mass,
                            const SpectrumOptions& options = {});

// Five log-spaced small heat times (METHOD-NOTES "Heat times"): in the lower part of
// [4 ln10 / lambda_E, 4 ln10 / lambda_1]: t_i = t_min * (t_max / t_min)^(fraction * i / (count-1)).
std::vector<double> default_heat_times(const Spectrum& spectrum, int count = 5, double fraction = 0.5);

// Heat kernel k_t(p, r) = sum_l exp(-t lambda_l) phi_l(p) phi_l(r) (Section 4.4).
double heat_kernel(const Spectrum& spectrum, double t, int p, int r);

// Heat kernel for all vertices against a set of reference vertices: #V by |refs| matrix, column c is
// k_t(., refs[c]).
Eigen::MatrixXd heat_kernel_columns(const Spectrum& spectrum, double t, const std::vector<int>& refs);
// The same at some vertices only: |rows| by |refs|, entry (i, c) is k_t(rows[i], refs[c]). Memory in
// |rows|, not #V (the sparse stage needs the heat kernel at its path vertices alone).
Eigen::MatrixXd heat_kernel_block(const Spectrum& spectrum, double t, const std::vector<int>& rows,
                                  const std::vector<int>& refs);

// Heat kernel signature k_t(v, v) for every vertex, averaged over `times` and divided by its maximum
// so that it lies in [0, 1] (the descriptor f of the HKS filter, Section 4.8). A lone spike, a maximum
// more than `spike_ratio` times the 99th percentile, would squash every other value towards 0: then
// f is divided by that percentile instead and clamped at 1 (0: always the maximum, the paper's).
Eigen::VectorXd heat_kernel_signature(const Spectrum& spectrum, const std::vector<double>& times,
                                      double spike_ratio = 2.0);

}  // namespace reodesic
