#pragma once
// Sparse Cholesky factorisation of a symmetric matrix with CHOLMOD (LL^T, supernodal or
// simplicial as the options or CHOLMOD's analysis choose), with
// - reuse of the symbolic analysis (fill-reducing ordering, supernode structure) while the
//   sparsity pattern of the lower triangle (plus diagonal) stays within the analysed one, the
//   entries it lacks explicit zeros: a contact that opens and closes again between Newton
//   iterations costs no analysis. A pattern outside it is analysed alone, so entries of
//   contacts long gone do not accumulate in the factor. A matrix with exactly the pattern of
//   the previous call (the Newton iterations of a load step) only has its values gathered;
// - no per-factorisation copy: the analysis lays out the permuted matrix Q H Q^T in the
//   triangle CHOLMOD's numerical factorisation reads, with a map from H's entries, and CHOLMOD
//   factorises it in its natural order (the solves apply Q); the factor is bit for bit the
//   one CHOLMOD computes, with its own permuted copy, from H stored with the analysed pattern;
// - shift-and-retry: when H is not positive definite, factorise H + tau M instead, with
//   M = diag(metric) (identity by default) and
//       tau_0 = initial_shift * mean_j(|H_jj| / M_jj),   tau_{k+1} = shift_growth * tau_k,
//   until the factorisation succeeds or tau exceeds max_shift * mean_j(|H_jj| / M_jj).
//   (If the mean diagonal is 0 or not finite, 1 is used in its place.)
//
// Only the lower triangle of H (and its diagonal) is read.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>

namespace tangle {

struct CholeskyOptions {
  /// Fill-reducing ordering of the analysis: CHOLMOD's default choice (AMD, then METIS where
  /// AMD fills much, keeping the better), or one method alone.
  enum class Ordering { Auto, Amd, Metis, Nesdis, Natural } ordering = Ordering::Auto;
  /// Factor kind: CHOLMOD's choice from the analysis' flop count per nonzero, or forced.
  /// Simplicial by default: the Hessians of chains of spheres with sparse contacts fill little,
  /// and on them the supernodal factor, which CHOLMOD picks for a settled pile, is slower
  /// (BM_BundlePileFactorize in bench/bench_bundle.cpp).
  enum class Kind { Auto, Supernodal, Simplicial } kind = Kind::Simplicial;
  double initial_shift = 1e-6;  ///< first shift, relative to the mean diagonal; > 0
  double shift_growth = 10.0;   ///< factor between shifts; > 1
  double max_shift = 1e6;       ///< largest shift tried, relative to the mean diagonal; >= initial_shift
  /// Throws InputError naming the offending option and its value.
  void validate() const;
};

/// What the last symbolic analysis found: the nonzeros of L and the flops of one numerical
/// factorisation, the ordering chosen and whether the factor is supernodal.
struct CholeskyAnalysis {
  double factor_nonzeros = 0;
  double flops = 0;
  std::string ordering;
  bool supernodal = false;
};

struct CholeskyStats {
  long analyses = 0;        ///< symbolic analyses (pattern first seen or changed)
  long factorizations = 0;  ///< numerical factorisations attempted (including failed ones)
  long shifts = 0;          ///< factorisations attempted with a retry shift tau > 0
  long shifted_solves = 0;  ///< successful factorize() calls that needed a shift
  long failures = 0;        ///< factorize() calls that failed even at the largest shift
  double last_shift = 0.0;  ///< tau of the last successful factorize() (0: no shift)
};

class SparseCholesky {
 public:
  using SparseMatrix = Eigen::SparseMatrix<double>;

  explicit SparseCholesky(const CholeskyOptions& options = {});
  ~SparseCholesky();
  SparseCholesky(const SparseCholesky&) = delete;
  SparseCholesky& operator=(const SparseCholesky&) = delete;

  /// Factorise H + reg M, or H + (reg + tau) M with the smallest tau of the shift sequence
  /// that succeeds (see the top of this file). metric: M's diagonal (size n, entries > 0) or
  /// nullptr for I. reg >= 0 is a fixed regularisation (absolute, in units of M).
  /// Returns false when no shift up to the cap works or H has non-finite entries; then
  /// last_error() says why and solve() must not be called.
  bool factorize(const SparseMatrix& H, const Eigen::VectorXd* metric = nullptr, double reg = 0.0);

  /// One attempt at H + reg M, no shift-and-retry: true (and a factor for solve()) iff it
  /// is positive definite.
  bool try_factorize(const SparseMatrix& H, const Eigen::VectorXd* metric = nullptr, double reg = 0.0);

  /// Solve (H + (reg + tau) M) x = b with the last successful factorisation.
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;

  /// One factorisation of H + shift * mean_diagonal() * M (no retries): true iff it is
  /// positive definite. With shift = 0 this is the plain positive-definiteness test; a small
  /// positive (relative) shift accepts semidefinite matrices (floppy modes) and rounding:
  /// it passes iff the smallest eigenvalue of M^-1/2 H M^-1/2 exceeds -shift * mean_diagonal().
  /// Invalidates the factor used by solve().
  bool is_positive_definite(const SparseMatrix& H, double shift = 0.0,
                            const Eigen::VectorXd* metric = nullptr);

  /// Number of shifted attempts in the last factorize() (0: H itself was factorised).
  int last_shift_count() const { return last_shift_count_; }
  /// tau of the last successful factorize().
  double last_shift() const { return stats_.last_shift; }
  /// reg + tau of the last successful factorize(): the total added to H.
  double last_total_shift() const { return last_total_shift_; }
  /// Mean of |H_jj| / M_jj of the last matrix given (the unit of the shifts).
  double mean_diagonal() const { return mean_diagonal_; }
  const std::string& last_error() const { return last_error_; }
  const CholeskyStats& stats() const { return stats_; }
  /// Of the last symbolic analysis (zeros before the first).
  CholeskyAnalysis analysis() const;
  const CholeskyOptions& options() const { return options_; }

 private:
  struct Impl;
  bool prepare(const SparseMatrix& H, const Eigen::VectorXd* metric);
  bool attempt(double shift);

  CholeskyOptions options_;
  std::unique_ptr<Impl> impl_;
  CholeskyStats stats_;
  int last_shift_count_ = 0;
  double mean_diagonal_ = 0.0;
  double last_total_shift_ = 0.0;
  bool factor_ok_ = false;
  std::string last_error_;
};

}  // namespace tangle
