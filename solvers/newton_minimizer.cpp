#include "solvers/newton_minimizer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "solvers/solver_keys.hpp"
#include "src/core/errors.hpp"

namespace tangle {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void check_problem_scales(const MinimizationProblem& problem) {
  const double F = problem.force_scale(), L = problem.length_scale();
  if (!(F > 0.0) || !std::isfinite(F)) {
    std::ostringstream os;
    os << "problem force_scale() = " << F << " must be finite and > 0";
    throw InvariantError(os.str());
  }
  if (!(L > 0.0) || !std::isfinite(L)) {
    std::ostringstream os;
    os << "problem length_scale() = " << L << " must be finite and > 0";
    throw InvariantError(os.str());
  }
}

/// How the step matrix was factorised.
struct StepFactorization {
  bool ok = false;         ///< false: no factorisation succeeded
  bool projected = false;  ///< the projected Hessian (the exact one was not positive definite)
  int shifts = 0;          ///< shift-and-retry steps of the projected one
};

/// Factorises the step matrix at the problem's current state into `cholesky`: with
/// ExactWhenDefinite the exact Hessian + eps M if that is positive definite, else the projected
/// Hessian + eps M with shift-and-retry. H and m are workspaces: the matrix factorised and its
/// diagonal scale M.
StepFactorization factorize_step_matrix(MinimizationProblem& problem, HessianStrategy strategy, double eps,
                                        SparseCholesky& cholesky, Eigen::SparseMatrix<double>& H,
                                        Eigen::VectorXd& m) {
  const Eigen::Index n = problem.size();
  StepFactorization f;
  if (strategy == HessianStrategy::ExactWhenDefinite) {
    problem.exact_hessian(H);
    TANGLE_CHECK(H.rows() == n && H.cols() == n, "problem exact Hessian has the wrong size");
    m = diagonal_scale(problem, H);
    if (cholesky.try_factorize(H, &m, eps)) {
      f.ok = true;
      return f;
    }
  }
  f.projected = true;
  problem.hessian(H);
  TANGLE_CHECK(H.rows() == n && H.cols() == n, "problem Hessian has the wrong size");
  m = diagonal_scale(problem, H);
  f.ok = cholesky.factorize(H, &m, eps);
  f.shifts = cholesky.last_shift_count();
  return f;
}

}  // namespace

void NewtonOptions::validate() const {
  using schema::closed;
  using schema::open;
  std::vector<OptionProblem> p;
  auto check = [&](const char* name, double value, std::optional<schema::Bound> min,
                   std::optional<schema::Bound> max = std::nullopt) {
    check_internal_option("newton", name, value, min, max, p);
  };
  auto check_unless_off = [&](const char* name, double value) {  // +infinity switches the option off
    if (value != std::numeric_limits<double>::infinity()) check(name, value, open(0));
  };
  check("rtol", rtol, open(0));
  check_unless_off("decrement_tolerance", decrement_tolerance);
  check("max_iterations", max_iterations, closed(1));
  check("armijo_c1", armijo_c1, open(0), open(1));
  check("backtracking", backtracking, open(0), open(1));
  check("min_step", min_step, open(0), closed(1));
  check("regularization", regularization, closed(0));
  check_unless_off("max_step", max_step);
  check("stability_shift", stability_shift, closed(0));
  check("chord_ratio", chord_ratio, open(0), open(1));
  throw_option_problems(p);
  cholesky.validate();
}

Eigen::VectorXd diagonal_scale(const MinimizationProblem& problem, const Eigen::SparseMatrix<double>& H) {
  const Eigen::Index n = problem.size();
  const std::vector<bool> rot = problem.rotation_mask();
  double sum[2] = {0.0, 0.0};
  long count[2] = {0, 0};
  for (Eigen::Index j = 0; j < n; ++j) ++count[rot[static_cast<size_t>(j)] ? 1 : 0];
  for (Eigen::Index j = 0; j < H.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(H, j); it; ++it)
      if (it.row() == j) sum[rot[static_cast<size_t>(j)] ? 1 : 0] += std::abs(it.value());
  const double F = problem.force_scale(), L = problem.length_scale();
  const double fallback[2] = {F / L, F * L};
  double mean[2];
  for (int k = 0; k < 2; ++k) {
    mean[k] = count[k] ? sum[k] / static_cast<double>(count[k]) : fallback[k];
    if (!(mean[k] > 0.0) || !std::isfinite(mean[k])) mean[k] = fallback[k];
  }
  Eigen::VectorXd m(n);
  for (Eigen::Index j = 0; j < n; ++j) m[j] = mean[rot[static_cast<size_t>(j)] ? 1 : 0];
  return m;
}

Stability check_stability(MinimizationProblem& problem, SparseCholesky& cholesky, double shift,
                          std::string* diagnosis) {
  Eigen::SparseMatrix<double> H;
  problem.exact_hessian(H);
  const Eigen::VectorXd m = diagonal_scale(problem, H);
  if (cholesky.is_positive_definite(H, shift, &m)) return Stability::Stable;
  if (diagnosis) {
    std::ostringstream os;
    os << "unstable equilibrium: the exact Hessian is not positive definite (saddle or maximum)";
    if (!cholesky.last_error().empty()) os << " [" << cholesky.last_error() << "]";
    const Eigen::VectorXd d = H.diagonal();
    if (d.size() && (d.array() < 0.0).any()) {
      Eigen::VectorXd neg = (-d).cwiseMax(0.0);
      os << "; most negative diagonal entries at " << dominant_dofs(problem, neg, m);
    }
    *diagnosis = os.str();
  }
  return Stability::Unstable;
}

NewtonMinimizer::NewtonMinimizer(const NewtonOptions& options)
    : options_((options.validate(), options)),
      cholesky_(options.cholesky),
      stability_cholesky_(options.cholesky) {}

SolveResult NewtonMinimizer::solve(MinimizationProblem& problem, int max_iterations, int stall_window) {
  const auto t0 = std::chrono::steady_clock::now();
  check_problem_scales(problem);
  TANGLE_CHECK(max_iterations >= 1, "Newton solve with fewer than one iteration");
  const NewtonOptions& o = options_;
  const Eigen::Index n = problem.size();
  const Eigen::VectorXd fscale = problem.dof_force_scales();
  const Eigen::VectorXd lscale = problem.dof_length_scales();
  const double F = problem.force_scale(), L = problem.length_scale();
  const double energy_scale = F * L;
  const double eps_mach = std::numeric_limits<double>::epsilon();

  SolveResult res;
  Eigen::VectorXd g(n), g_trial(n), p(n), sd(n);
  Eigen::SparseMatrix<double> H;

  double E = problem.energy();
  problem.gradient(g);
  ++res.function_evaluations;
  double r = scaled_max_norm(g, fscale);

  auto finish = [&](bool converged, const std::string& reason, const std::string& diagnosis) {
    res.converged = converged;
    res.reason = reason;
    res.diagnosis = diagnosis;
    res.residual = n ? g.cwiseAbs().maxCoeff() : 0.0;
    res.scaled_residual = r;
    res.energy = E;
    if (converged && o.check_stability) {
      std::string diag;
      res.stability = check_stability(problem, stability_cholesky_, o.stability_shift, &diag);
      if (res.stability == Stability::Unstable) res.diagnosis = diag;
    }
    res.wall_seconds = seconds_since(t0);
    return res;
  };
  auto where = [&](const char* what) {
    std::ostringstream os;
    os << what << "; scaled residual " << r << " (tolerance " << o.rtol << "), largest at "
       << dominant_dofs(problem, g, fscale);
    return os.str();
  };

  int stalling_steps = 0;  // steps in a row on the projected Hessian that the step cap left whole
  for (;;) {  // one pass per accepted step (res.iterations of them)
    res.residual_history.push_back(r);
    if (!std::isfinite(E) || !std::isfinite(r))
      return finish(false, "non-finite energy or gradient", where("non-finite energy or gradient"));
    const bool grad_ok = r <= o.rtol;
    if (grad_ok && std::isinf(o.decrement_tolerance))
      return finish(true, "gradient below tolerance", "");
    // Chord steps are not counted against the limit: each cuts the residual by chord_ratio.
    const int fresh_iterations = res.iterations - res.chord_steps;
    if (fresh_iterations >= max_iterations && !grad_ok)
      return finish(false, "maximum number of iterations reached", where("no convergence"));
    if (stall_window > 0 && stalling_steps >= stall_window && !grad_ok &&
        !(r < 0.5 * res.residual_history[res.iterations - stall_window]))
      return finish(false,
                    "stalled (the residual did not halve in " + std::to_string(stall_window) + " iterations)",
                    where("no convergence"));

    // Newton direction: a chord step on the kept factor, else the regularised (and if need be
    // shifted) Hessian.
    const bool chord = o.reuse_factorization && chord_size_ == n;
    const double eps = o.regularization * std::clamp(r, 1e-8, 1.0);
    bool solved = false;
    bool projected = false;
    Eigen::VectorXd m;
    if (chord) {
      m = chord_metric_;
      solved = true;
    } else {
      const StepFactorization f = factorize_step_matrix(problem, o.hessian_strategy, eps, cholesky_, H, m);
      solved = f.ok;
      projected = f.projected;
      res.shifts += f.shifts;
      chord_size_ = solved && o.reuse_factorization ? n : -1;
      if (chord_size_ == n) chord_metric_ = m;
    }
    ++res.linear_solves;
    if (solved) {
      p = cholesky_.solve(-g);
      solved = p.allFinite();
    }
    if (solved && grad_ok) {
      // lambda^2 = g^T (H + eps M + tau M)^-1 g >= 0 (up to rounding).
      const double lambda = std::sqrt(std::max(-g.dot(p), 0.0));
      if (lambda / std::sqrt(energy_scale) <= o.decrement_tolerance)
        return finish(true, "gradient and Newton decrement below tolerance", "");
    }
    const bool newton = solved && -g.dot(p) > 1e-12 * g.norm() * p.norm();
    sd = -(g.array() / m.array()).matrix();
    if (fresh_iterations >= max_iterations)
      return finish(false, "maximum number of iterations reached (Newton decrement above tolerance)",
                    where("no convergence"));

    // Line search along Newton, then (once) along steepest descent.
    bool accepted = false, capped = false;
    for (int attempt = newton ? 0 : 1; attempt < (chord ? 1 : 2) && !accepted; ++attempt) {
      if (attempt == 1) {
        p = sd;
        ++res.steepest_descent_steps;
      }
      const double pmax = scaled_max_norm(p, lscale);
      capped = pmax > o.max_step;
      if (capped) p *= o.max_step / pmax;
      const double slope = g.dot(p);
      if (!(slope < 0.0)) continue;
      problem.save();
      for (double alpha = 1.0; alpha >= o.min_step; alpha *= o.backtracking) {
        problem.apply_step(alpha * p);
        const double E_trial = problem.energy();
        bool ok = false;
        bool have_gradient = false;
        if (std::isfinite(E_trial)) {
          // The test of the energy is meaningful while the first-order change alpha |g.p| is
          // above the rounding of E; the decrease it asks for is then at least that rounding.
          const double rounding = 100.0 * eps_mach * std::max(std::abs(E), energy_scale);
          if (alpha * std::abs(slope) < rounding) {
            problem.gradient(g_trial);
            ++res.function_evaluations;
            have_gradient = true;
            ok = E_trial <= E + rounding && scaled_max_norm(g_trial, fscale) < r;
          } else {
            ok = E_trial <= E - std::max(o.armijo_c1 * alpha * std::abs(slope), rounding);
          }
        }
        if (ok) {
          if (!have_gradient) {
            problem.gradient(g_trial);
            ++res.function_evaluations;
          }
          E = E_trial;
          g.swap(g_trial);
          r = scaled_max_norm(g, fscale);
          accepted = true;
          break;
        }
        problem.restore();
      }
    }
    if (chord && (!accepted || problem.left_region())) {
      // The kept factor no longer serves: this iteration again with a fresh one.
      if (accepted) {
        problem.restore();
        E = problem.energy();
        problem.gradient(g);
        ++res.function_evaluations;
        r = scaled_max_norm(g, fscale);
      }
      chord_size_ = -1;
      res.residual_history.pop_back();
      continue;
    }
    if (accepted && problem.left_region()) {
      ++res.iterations;
      res.left_region = true;
      return finish(false, "the state left the problem's region", where("left the region"));
    }
    if (!accepted) {
      if (grad_ok)  // the residual is below tolerance and no step improves: the best we can do
        return finish(true, "gradient below tolerance (Newton decrement test limited by rounding)", "");
      return finish(false, "line search failed", where("line search failed (no decrease along Newton or steepest descent)"));
    }
    if (chord && !(r <= o.chord_ratio * res.residual_history.back())) chord_size_ = -1;
    ++res.iterations;
    res.chord_steps += chord;
    stalling_steps = capped || !projected ? 0 : stalling_steps + 1;
  }
}

}  // namespace tangle
