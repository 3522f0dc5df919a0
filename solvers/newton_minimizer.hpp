#pragma once
// Newton energy minimiser with CHOLMOD, backtracking Armijo line search and a stability
// check of the equilibrium it reaches.
//
// Notation: g = gradient, H = problem.hessian() (projected), r = max_i |g_i| / f_i the
// scaled residual with f = problem.dof_force_scales(), F = force_scale(),
// L = length_scale(), M = diag(m) the "diagonal scale" of H: m_i is the mean |H_jj| over
// the dofs j of the same kind as i (translation or rotation); a kind whose mean is zero or
// not finite uses F/L (translations) or F L (rotations).
//
// Iteration k (state u_k):
//  1. g, r. If r <= rtol and decrement_tolerance is infinite: converged.
//  2. Regularisation eps = regularization * clamp(r, 1e-8, 1) (dimensionless, times M): it
//     falls with the residual (the perturbation of the Newton step stays O(r^2), so the
//     convergence stays quadratic) down to regularization * 1e-8 (1e-14 of the diagonal scale
//     by default, below the accuracy of any step) and removes the singularity of floppy
//     modes (zero-stiffness directions) at every iterate.
//  3. Hessian and factorisation. hessian_strategy = ExactWhenDefinite (default): try
//     exact_hessian() + eps M in one factorisation; if it is not positive definite, take
//     hessian() (projected) + eps M with shift-and-retry (SparseCholesky; shifts tau in units
//     of M). Near a stable minimum the exact Hessian is definite and Newton converges
//     quadratically; a projected Hessian alone converges only linearly where the projection
//     changes it (e.g. compressed springs). hessian_strategy = Projected: always hessian().
//     Then p = -(H + eps M + tau M)^-1 g.
//  4. Newton decrement lambda = sqrt(-g.p) = sqrt(p^T (H + eps M + tau M) p).
//     CONVERGED iff r <= rtol AND lambda / sqrt(F L) <= decrement_tolerance
//     (p from a successful factorisation); the step is then not taken, and the reported state is
//     the one whose residual satisfied the test. The reported residual is always the
//     unregularised gradient.
//  5. If the factorisation failed or p is not a descent direction
//     (-g.p <= 1e-12 |g| |p|), use steepest descent in the metric M: p = -M^-1 g.
//  6. If max_i |p_i| / l_i > max_step (l = dof_length_scales()), scale p down to max_step.
//  7. Backtracking Armijo line search: alpha = 1, backtracking, ...; while the first-order
//     change alpha |g.p| is above the rounding of E, rho = 100 eps_mach max(|E|, F L), accept
//     when E(u + alpha p) <= E(u) - max(armijo_c1 alpha |g.p|, rho). Below rho the energy cannot
//     discriminate and the step is accepted iff the scaled residual decreases. Rejected trial
//     states are restored. If alpha falls below min_step along the Newton direction, the
//     line search is repeated once along steepest descent; if that fails too: failure,
//     unless r <= rtol already (then converged, reason "... limited by rounding").
// Chord steps (reuse_factorization): the factor of the last fresh Hessian, from this solve or
// an earlier one on a problem of the same size, gives the step p = -(H_old + ...)^-1 g (a
// descent direction, H_old being positive definite) while each such step cuts the scaled
// residual by chord_ratio or more; a chord step that falls short, fails its line search or
// leaves the problem's region is followed by (or retried with) a fresh factorisation. For
// sequences of nearby problems (the relaxation steps of a snap), where the Hessian changes
// little from one solve to the next and a factorisation costs many gradients.
// After convergence (check_stability): the exact Hessian is factorised without shift (but
// for a tolerance, stability_shift, relative to M): positive definite -> Stable, else
// Unstable (saddle or maximum; a diagnosis is written, converged stays true).
#include <limits>

#include "solvers/minimization_problem.hpp"
#include "solvers/sparse_cholesky.hpp"

namespace tangle {

enum class HessianStrategy { ExactWhenDefinite, Projected };

struct NewtonOptions {
  HessianStrategy hessian_strategy = HessianStrategy::ExactWhenDefinite;
  double rtol = 1e-8;                 ///< scaled residual tolerance; > 0
  double decrement_tolerance = 1e-6;  ///< lambda / sqrt(F L) tolerance; > 0 (+inf: no test)
  int max_iterations = 50;            ///< >= 1
  double armijo_c1 = 1e-4;            ///< sufficient-decrease constant; in (0, 1)
  double backtracking = 0.5;          ///< step reduction factor; in (0, 1)
  double min_step = 1e-10;            ///< smallest line-search alpha; in (0, 1]
  double regularization = 1e-6;       ///< floppy-mode regularisation factor; >= 0
  double max_step = std::numeric_limits<double>::infinity();  ///< scaled max step; > 0 (+inf: no cap)
  bool check_stability = true;
  double stability_shift = 1e-10;     ///< tolerance of the stability check; >= 0
  bool reuse_factorization = false;   ///< chord steps (above)
  double chord_ratio = 0.5;           ///< residual reduction a chord step must reach; in (0, 1)
  CholeskyOptions cholesky;
  /// Throws InputError naming the offending option and its value.
  void validate() const;
};

class NewtonMinimizer {
 public:
  explicit NewtonMinimizer(const NewtonOptions& options = {});  ///< validates the options
  /// Minimise from the problem's current state; leaves the problem at the final state.
  SolveResult solve(MinimizationProblem& problem) { return solve(problem, options_.max_iterations); }
  /// The same within max_iterations (>= 1) iterations instead of the options'. stall_window
  /// > 0: stops unconverged ("stalled") once stall_window steps in a row on the projected
  /// Hessian (the exact one indefinite), none cut by max_step, have not halved the scaled
  /// residual: there the projection makes Newton crawl. For a caller that has a cheaper way
  /// than iterating on (the quasi-static path retries the increment smaller); a walk of capped
  /// steps towards a far minimum, or slow convergence on the exact Hessian, is not stopped.
  SolveResult solve(MinimizationProblem& problem, int max_iterations, int stall_window = 0);
  const NewtonOptions& options() const { return options_; }
  /// reuse_factorization: the next solve starts on a fresh factorisation.
  void forget_factorization() { chord_size_ = -1; }
  /// Statistics of the factorisations used for steps (accumulated over solve() calls, so a
  /// load stepper reuses the symbolic analysis across increments).
  const CholeskyStats& cholesky_stats() const { return cholesky_.stats(); }

 private:
  NewtonOptions options_;
  SparseCholesky cholesky_;
  SparseCholesky stability_cholesky_;
  // reuse_factorization: cholesky_ holds a positive definite factor of a problem of this size
  // (-1: none), factorised with the diagonal scale chord_metric_.
  Eigen::Index chord_size_ = -1;
  Eigen::VectorXd chord_metric_;
};

// ---- Shared by NewtonMinimizer and KinsolSolver -----------------------------------------

/// The per-kind diagonal scale m of H described at the top of this file.
Eigen::VectorXd diagonal_scale(const MinimizationProblem& problem, const Eigen::SparseMatrix<double>& H);

/// Stability of the problem's current state: positive definiteness of exact_hessian() + 
/// shift M (M = diagonal_scale of the exact Hessian). Writes a diagnosis when Unstable.
Stability check_stability(MinimizationProblem& problem, SparseCholesky& cholesky, double shift,
                          std::string* diagnosis);

}  // namespace tangle
