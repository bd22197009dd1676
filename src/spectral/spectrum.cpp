// Laplacian eigenpairs (Eq. 6, Section 4.4) by Spectra's shift-invert Lanczos, heat kernel and HKS.
#include "reodesic/spectral/spectrum.h"

#include <Spectra/SymGEigsShiftSolver.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "reodesic/core/errors.h"

namespace reodesic {

namespace {

using SpMat = Eigen::SparseMatrix<double>;

// Below this many vertices a dense generalized eigen-solve is both faster and more robust than
// Lanczos (which needs ncv well below the matrix size to be worth anything).
constexpr int kDenseLimit = 300;

// (L - sigma A)^{-1} x for Spectra, factorised once by a sparse LDLT. Spectra's own SymShiftInvert
// uses SparseLU for sparse matrices; L - sigma A with sigma < 0 is symmetric positive definite, so
// a symmetric factorisation with fill-reducing AMD ordering does half the work.
class LdltShiftInvert {
 public:
  using Scalar = double;

  LdltShiftInvert(const SpMat& L, const Eigen::VectorXd& mass) : L_(L), mass_(mass) {}

  Eigen::Index rows() const { return L_.rows(); }
  Eigen::Index cols() const { return L_.cols(); }

  void set_shift(double sigma) {
    SpMat M = L_;
    // Every active vertex has a stored, positive diagonal entry (see active_vertices()).
    for (Eigen::Index i = 0; i < M.rows(); ++i) M.coeffRef(i, i) -= sigma * mass_[i];
    ldlt_.compute(M);
    if (ldlt_.info() != Eigen::Success)
      throw SolverError("laplacian_spectrum: sparse LDLT factorisation of L - sigma A failed");
  }

  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.noalias() = ldlt_.solve(x);
  }

 private:
  const SpMat& L_;
  const Eigen::VectorXd& mass_;
  Eigen::SimplicialLDLT<SpMat, Eigen::Lower, Eigen::AMDOrdering<int>> ldlt_;
};

// y = A x for the diagonal lumped mass A (Spectra's B operator; also its inner product).
class DiagonalMassProd {
 public:
  using Scalar = double;
  explicit DiagonalMassProd(const Eigen::VectorXd& mass) : mass_(mass) {}
  Eigen::Index rows() const { return mass_.size(); }
  Eigen::Index cols() const { return mass_.size(); }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.array() = mass_.array() * x.array();
  }

 private:
  const Eigen::VectorXd& mass_;
};

// Connected components of the graph of off-diagonal non-zeros (union-find).
int count_components(const SpMat& L) {
  const int n = static_cast<int>(L.rows());
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (int col = 0; col < L.outerSize(); ++col)
    for (SpMat::InnerIterator it(L, col); it; ++it)
      if (it.row() != col && it.value() != 0.0) {
        const int a = find(static_cast<int>(it.row())), b = find(col);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  int count = 0;
  for (int i = 0; i < n; ++i) count += (find(i) == i);
  return count;
}

struct RawPairs {
  Eigen::VectorXd values;   // ascending
  Eigen::MatrixXd vectors;  // A-orthonormal
};

RawPairs solve_dense(const SpMat& L, const Eigen::VectorXd& mass) {
  // L phi = lambda A phi  <=>  (A^-1/2 L A^-1/2) y = lambda y, phi = A^-1/2 y.
  const Eigen::VectorXd inv_sqrt = mass.cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd S = inv_sqrt.asDiagonal() * Eigen::MatrixXd(L) * inv_sqrt.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  if (es.info() != Eigen::Success) throw SolverError("laplacian_spectrum: dense eigen-solve failed");
  return {es.eigenvalues(), inv_sqrt.asDiagonal() * es.eigenvectors()};
}

RawPairs solve_lanczos(const SpMat& L, const Eigen::VectorXd& mass, int nev, const SpectrumOptions& opt) {
  const int m = static_cast<int>(L.rows());
  const int ncv = std::min(m, std::max(2 * nev + 1, 20));
  LdltShiftInvert op(L, mass);
  DiagonalMassProd bop(mass);
  // Shift-invert: the Ritz values nu = 1 / (lambda - sigma) of largest magnitude are the eigenvalues
  // nearest sigma, i.e. the smallest ones since sigma < 0 <= lambda. The constructor factorises once.
  Spectra::SymGEigsShiftSolver<LdltShiftInvert, DiagonalMassProd, Spectra::GEigsMode::ShiftInvert> eigs(
      op, bop, nev, ncv, opt.shift);
  eigs.init();  // fixed-seed start vector: deterministic
  eigs.compute(Spectra::SortRule::LargestMagn, opt.max_iterations, opt.tolerance,
               Spectra::SortRule::SmallestAlge);
  if (eigs.info() != Spectra::CompInfo::Successful)
    throw SolverError("laplacian_spectrum: Spectra did not converge (" + std::to_string(nev) +
                      " eigenpairs, " + std::to_string(opt.max_iterations) + " iterations)");
  return {eigs.eigenvalues(), eigs.eigenvectors()};
}

}  // namespace

Spectrum laplacian_spectrum(const Eigen::SparseMatrix<double>& L, const Eigen::VectorXd& mass,
                            const SpectrumOptions& options) {
  const int n = static_cast<int>(L.rows());
  const int E = options.num_eigenpairs;
  if (L.cols() != n || mass.size() != n)
    throw InvalidInputError("laplacian_spectrum: L must be square and match the mass vector");
  if (E < 1) throw InvalidInputError("laplacian_spectrum: num_eigenpairs must be at least 1");
  if (E >= n) throw InvalidInputError("laplacian_spectrum: need more vertices than eigenpairs");
  if (!(options.shift < 0.0))
    throw InvalidInputError("laplacian_spectrum: the shift must be negative (L is singular at 0)");
  if (!mass.allFinite() || !(mass.minCoeff() > 0.0))
    throw InvalidInputError("laplacian_spectrum: masses must be positive and finite");

  // Vertices with an empty row (unreferenced, or only in zero-area triangles) would each be a zero
  // mode of their own; they are left out of the solve and their eigenfunctions are 0 there.
  std::vector<int> active;
  std::vector<int> local(n, -1);
  for (int i = 0; i < n; ++i)
    if (L.coeff(i, i) > 0.0) {
      local[i] = static_cast<int>(active.size());
      active.push_back(i);
    }
  const int m = static_cast<int>(active.size());
  if (E >= m) throw InvalidInputError("laplacian_spectrum: fewer referenced vertices than eigenpairs");

  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(static_cast<std::size_t>(L.nonZeros()));
  for (int col = 0; col < L.outerSize(); ++col)
    for (SpMat::InnerIterator it(L, col); it; ++it)
      if (local[it.row()] >= 0 && local[col] >= 0) trip.emplace_back(local[it.row()], local[col], it.value());
  SpMat Ls(m, m);
  Ls.setFromTriplets(trip.begin(), trip.end());
  Eigen::VectorXd Ms(m);
  for (int k = 0; k < m; ++k) Ms[k] = mass[active[k]];

  // Zero modes (one per connected component) are computed alongside and dropped. The threshold is
  // relative to the operator's own scale, mean(L_ii / A_ii) ~ 1/h^2, which exceeds the first genuine
  // eigenvalue ~ 1/area by a factor ~ #V, while the computed zero modes sit at round-off level.
  const double scale = (Ls.diagonal().array() / Ms.array()).mean();
  const double threshold = 1e-8 * scale;

  // A few pairs beyond E + C: a Krylov method finds the extra copies of an exactly repeated eigenvalue
  // (symmetric shapes: the sphere's 7-fold l = 3) only through round-off, and the extra room lets them
  // converge instead of being passed over for the next eigenvalue (measured on icospheres 3-5).
  constexpr int kExtraPairs = 5;
  int nev = std::min(E + count_components(Ls) + kExtraPairs, m - 1);
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  for (;;) {
    RawPairs raw = m <= kDenseLimit ? solve_dense(Ls, Ms) : solve_lanczos(Ls, Ms, nev, options);
    std::vector<int> keep;
    for (int i = 0; i < raw.values.size() && static_cast<int>(keep.size()) < E; ++i)
      if (raw.values[i] > threshold) keep.push_back(i);
    if (static_cast<int>(keep.size()) == E) {
      values.resize(E);
      vectors.resize(m, E);
      for (int c = 0; c < E; ++c) {
        values[c] = raw.values[keep[c]];
        vectors.col(c) = raw.vectors.col(keep[c]);
      }
      break;
    }
    // Fewer non-zero pairs than asked: the component count was an underestimate (e.g. a component
    // held together only by zero weights). Ask for the shortfall more.
    if (m <= kDenseLimit || nev >= m - 1)
      throw InvalidInputError("laplacian_spectrum: the mesh has too many connected components for " +
                              std::to_string(E) + " non-zero eigenpairs");
    nev = std::min(nev + E - static_cast<int>(keep.size()), m - 1);
  }

  Spectrum out;
  out.values = values;
  out.vectors = Eigen::MatrixXd::Zero(n, E);
  for (int c = 0; c < E; ++c) {
    // Fix the sign (largest-magnitude entry positive, first one on ties) so that the output does not
    // depend on the Lanczos start vector.
    Eigen::Index arg = 0;
    vectors.col(c).cwiseAbs().maxCoeff(&arg);
    const double sign = vectors(arg, c) < 0.0 ? -1.0 : 1.0;
    for (int k = 0; k < m; ++k) out.vectors(active[k], c) = sign * vectors(k, c);
  }
  return out;
}

std::vector<double> default_heat_times(const Spectrum& spectrum, int count, double fraction) {
  const auto E = spectrum.values.size();
  if (E < 1) throw InvalidInputError("default_heat_times: empty spectrum");
  if (count < 1) throw InvalidInputError("default_heat_times: count must be at least 1");
  // Sun et al. 2009: t in [4 ln10 / lambda_E, 4 ln10 / lambda_1], where the heat kernel is neither
  // dominated by the truncation (small t) nor by the first eigenfunction alone (large t).
  const double t_min = 4.0 * std::log(10.0) / spectrum.values[E - 1];
  const double t_max = 4.0 * std::log(10.0) / spectrum.values[0];
  std::vector<double> times(count);
  for (int i = 0; i < count; ++i) {
    const double s = count == 1 ? 0.0 : fraction * i / (count - 1);
    times[i] = t_min * std::pow(t_max / t_min, s);
  }
  return times;
}

double heat_kernel(const Spectrum& spectrum, double t, int p, int r) {
  const auto n = spectrum.vectors.rows();
  if (p < 0 || p >= n || r < 0 || r >= n) throw InvalidInputError("heat_kernel: vertex out of range");
  const Eigen::ArrayXd decay = (-t * spectrum.values.array()).exp();
  return (decay * spectrum.vectors.row(p).transpose().array() * spectrum.vectors.row(r).transpose().array())
      .sum();
}

namespace {
// diag(e^{-t lambda}) phi(refs)^T: E by |refs|, the right factor of both heat kernel products.
Eigen::MatrixXd decayed_references(const Spectrum& spectrum, double t, const std::vector<int>& refs, const char* who) {
  const auto n = spectrum.vectors.rows();
  const Eigen::VectorXd decay = (-t * spectrum.values.array()).exp();
  Eigen::MatrixXd right(spectrum.values.size(), static_cast<Eigen::Index>(refs.size()));
  for (std::size_t c = 0; c < refs.size(); ++c) {
    if (refs[c] < 0 || refs[c] >= n) throw InvalidInputError(std::string(who) + ": vertex out of range");
    right.col(static_cast<Eigen::Index>(c)) = decay.cwiseProduct(spectrum.vectors.row(refs[c]).transpose());
  }
  return right;
}
}  // namespace

Eigen::MatrixXd heat_kernel_columns(const Spectrum& spectrum, double t, const std::vector<int>& refs) {
  return spectrum.vectors * decayed_references(spectrum, t, refs, "heat_kernel_columns");
}

Eigen::MatrixXd heat_kernel_block(const Spectrum& spectrum, double t, const std::vector<int>& rows,
                                  const std::vector<int>& refs) {
  const Eigen::MatrixXd right = decayed_references(spectrum, t, refs, "heat_kernel_block");
  for (int v : rows)
    if (v < 0 || v >= spectrum.vectors.rows()) throw InvalidInputError("heat_kernel_block: vertex out of range");
  const Eigen::MatrixXd left = spectrum.vectors(rows, Eigen::all);
  return left * right;
}

Eigen::VectorXd heat_kernel_signature(const Spectrum& spectrum, const std::vector<double>& times, double spike_ratio) {
  if (times.empty()) throw InvalidInputError("heat_kernel_signature: no heat times");
  // k_t(v, v) = sum_l e^{-t lambda_l} phi_l(v)^2, averaged over the times: weights per eigenpair.
  Eigen::VectorXd weight = Eigen::VectorXd::Zero(spectrum.values.size());
  for (double t : times) weight += (-t * spectrum.values.array()).exp().matrix();
  weight /= static_cast<double>(times.size());
  Eigen::VectorXd hks = spectrum.vectors.array().square().matrix() * weight;
  // Section 4.8: divided by the maximum so that f lies in [0, 1]. Not in the paper: a lone spike of
  // the HKS (the tip of a long stray triangle, where an eigenfunction peaks: a bumpy sphere with such a
  // fin had f's median at 0.017, the HKS filter refused every pair and the match failed) is cut to the
  // 99th percentile. On every mesh of ../shared/data the maximum is at most 1.49 times that
  // percentile, so f is the paper's there (NOTES.md section 66).
  double top = hks.size() > 0 ? hks.maxCoeff() : 0.0;
  if (spike_ratio > 0 && hks.size() > 0) {
    std::vector<double> sorted(hks.data(), hks.data() + hks.size());
    const auto k = static_cast<std::ptrdiff_t>(0.99 * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    const double p99 = sorted[static_cast<std::size_t>(k)];
    if (p99 > 0.0 && top > spike_ratio * p99) top = p99;
  }
  if (top > 0.0) hks = (hks / top).cwiseMin(1.0);
  return hks;
}

}  // namespace reodesic
