#pragma once
// SUNDIALS KINSOL (6.4) on the equilibrium equations of a MinimizationProblem: a second
// nonlinear solver on the same residual and Jacobian as NewtonMinimizer, for cross-checks.
//
// Unknowns: KINSOL owns u (size n), the displacement from the start state S0 (the problem's
// state when solve() is called), mapped to a state by the problem's retraction from S0:
//     state(u) = apply_step(u) applied to S0   (problem.save() at the start, restore() +
//     apply_step(u) at every evaluation),
// i.e. x = x0 + u_x and R = exp([theta]x) R0 (a fixed-base parametrisation of rotations).
// Residual: F(u) = problem.gradient() at state(u) (left gradient for rotations).
// Jacobian consistent with that residual:
//     J(u) = (H + C) B,
//   H = exact_hessian() at state(u) (or hessian() with use_exact_hessian = false), plus
//       jacobian_regularization diag(|H_ii|),
//   C = block diagonal, -1/2 [g_theta]x on each rotation triplet (g_left changes under a left
//       perturbation as dg = (H - 1/2 [g]x) dtheta), zero elsewhere,
//   B = block diagonal, the left Jacobian of SO(3) J_l(theta) on each rotation triplet (the
//       change of exp([theta]) R0 under d theta is a left perturbation J_l(theta) d theta),
//       identity on translations.
// J is not symmetric in general, hence the linear solver is SUNDIALS' sparse LU, KLU (a
// Cholesky factorisation would be wrong off equilibrium; KLU also makes this path an
// independent check of the CHOLMOD one). The KLU symbolic analysis is redone when the
// pattern of J changes.
// Strategy KIN_LINESEARCH, full Newton (KINSetMaxSetupCalls = 1: a Jacobian per iteration).
// Scaling: u_scale_i = 1 / dof_length_scales()_i, f_scale_i = 1 / dof_force_scales()_i, so
// KINSOL's stopping test ||f_scale F||_inf <= rtol is the scaled-residual test of
// NewtonMinimizer; max_newton_step bounds ||u_scale du||_2 of a step.
// Convergence: KINSOL returns success AND the final scaled residual (recomputed) <= rtol.
// KINSOL's line search works on ||F||, not on the energy: it can end on a saddle or a
// maximum. With check_stability the exact Hessian is tested for positive definiteness after
// convergence, exactly as NewtonMinimizer does.
// Every SUNDIALS return flag is checked; failures give converged = false and a diagnosis
// with KINSOL's flag name and its error message.
#include <limits>

#include "solvers/minimization_problem.hpp"
#include "solvers/sparse_cholesky.hpp"

namespace tangle {

struct KinsolOptions {
  double rtol = 1e-8;              ///< scaled residual tolerance (KINSetFuncNormTol); > 0
  int max_iterations = 50;         ///< KINSetNumMaxIters; >= 1
  double scaled_step_tol = 1e-14;  ///< KINSetScaledStepTol (scaled step max-norm); > 0
  double max_newton_step = 1e3;    ///< KINSetMaxNewtonStep (scaled 2-norm); > 0
  bool use_exact_hessian = true;   ///< Jacobian from exact_hessian() (else hessian())
  bool check_stability = true;
  double stability_shift = 1e-10;  ///< tolerance of the stability check; >= 0
  /// r >= 0: the Jacobian's H gets r diag(|H_ii|) added (r times the mean |H_jj| of the dofs of
  /// the same kind where H_ii = 0). KINSOL uses the Jacobian as is, and the rigid modes of a
  /// free body with no contact yet make it singular; a small r (1e-8) removes the singularity
  /// without changing the residual, hence the solution. Only KINSOL's steps see it: the
  /// problem's Hessians, and the stability check on them, are untouched.
  double jacobian_regularization = 0;
  /// Throws InputError naming the offending option and its value.
  void validate() const;
};

class KinsolSolver {
 public:
  explicit KinsolSolver(const KinsolOptions& options = {});  ///< validates the options
  /// Solve gradient = 0 from the problem's current state; leaves the problem at the final
  /// state (state(u) of KINSOL's last iterate, also on failure).
  /// Result: iterations = KINSOL nonlinear iterations, linear_solves = Jacobian
  /// factorisations, function_evaluations = residual evaluations, shifts = 0,
  /// residual_history = scaled residual at each Jacobian evaluation (the iterates) and the end.
  SolveResult solve(MinimizationProblem& problem) { return solve(problem, options_.max_iterations); }
  /// The same within max_iterations (>= 1) nonlinear iterations instead of the options'.
  SolveResult solve(MinimizationProblem& problem, int max_iterations);
  const KinsolOptions& options() const { return options_; }

 private:
  KinsolOptions options_;
  SparseCholesky stability_cholesky_;
};

}  // namespace tangle
