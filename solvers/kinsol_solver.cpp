#include "solvers/kinsol_solver.hpp"

#include <kinsol/kinsol.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_klu.h>
#include <sunmatrix/sunmatrix_sparse.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <sstream>
#include <vector>

#include "solvers/newton_minimizer.hpp"
#include "solvers/solver_keys.hpp"
#include "src/core/errors.hpp"

namespace tangle {

namespace {

Eigen::Matrix3d skew3(const Eigen::Vector3d& a) {
  Eigen::Matrix3d m;
  m << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return m;
}

/// Left Jacobian of SO(3): exp([phi + d]) = exp([J_l(phi) d]) exp([phi]) to first order.
Eigen::Matrix3d left_jacobian(const Eigen::Vector3d& phi) {
  const double a2 = phi.squaredNorm();
  double c1, c2;  // (1 - cos a)/a^2, (a - sin a)/a^3
  if (a2 < 1e-8) {
    c1 = 0.5 - a2 / 24.0;
    c2 = 1.0 / 6.0 - a2 / 120.0;
  } else {
    const double a = std::sqrt(a2);
    c1 = (1.0 - std::cos(a)) / a2;
    c2 = (a - std::sin(a)) / (a2 * a);
  }
  const Eigen::Matrix3d K = skew3(phi);
  return Eigen::Matrix3d::Identity() + c1 * K + c2 * K * K;
}

std::string flag_name(long flag) {
  char* s = KINGetReturnFlagName(flag);
  std::string name = s ? s : "unknown flag";
  std::free(s);
  return name;
}

/// Everything the callbacks need, and the SUNDIALS objects (freed in the destructor).
struct Session {
  MinimizationProblem& problem;
  const KinsolOptions& options;
  Eigen::Index n;
  Eigen::VectorXd fscale;
  std::vector<Eigen::Index> rotation_blocks;
  std::vector<bool> rotation_mask;
  Eigen::VectorXd u_eigen, g;
  Eigen::SparseMatrix<double> H, J;
  std::vector<sunindextype> pattern_ptr, pattern_idx;  // pattern given to KLU last
  std::vector<double> history;
  long jacobian_evaluations = 0;
  long residual_evaluations = 0;
  std::exception_ptr error;
  std::string messages;  // KINSOL's error messages

  SUNContext ctx = nullptr;
  N_Vector u = nullptr, uscale = nullptr, fscale_v = nullptr;
  SUNMatrix Jmat = nullptr;
  SUNLinearSolver LS = nullptr;
  void* kmem = nullptr;

  Session(MinimizationProblem& p, const KinsolOptions& o) : problem(p), options(o), n(p.size()) {}
  ~Session() {
    if (kmem) KINFree(&kmem);
    if (LS) SUNLinSolFree(LS);
    if (Jmat) SUNMatDestroy(Jmat);
    if (u) N_VDestroy(u);
    if (uscale) N_VDestroy(uscale);
    if (fscale_v) N_VDestroy(fscale_v);
    if (ctx) SUNContext_Free(&ctx);
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Move the problem to state(u): the start state retracted by u.
  void set_state(const double* ud) {
    u_eigen = Eigen::Map<const Eigen::VectorXd>(ud, n);
    problem.restore();
    problem.apply_step(u_eigen);
  }
};

int residual_fn(N_Vector uv, N_Vector fv, void* data) {
  Session& s = *static_cast<Session*>(data);
  try {
    s.set_state(N_VGetArrayPointer(uv));
    s.problem.gradient(s.g);
    ++s.residual_evaluations;
    if (s.g.size() != s.n) throw InvariantError("problem gradient has the wrong size");
    Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(fv), s.n) = s.g;
    return s.g.allFinite() ? 0 : 1;  // non-finite: recoverable, KINSOL may shorten the step
  } catch (...) {
    s.error = std::current_exception();
    return -1;
  }
}

/// H_ii += r |H_ii| (r times the mean |H_jj| over the dofs of the same kind, translation or
/// rotation, where H_ii = 0).
void regularize_diagonal(Eigen::SparseMatrix<double>& H, const std::vector<bool>& rotation, double r) {
  double mean[2] = {0, 0};
  int count[2] = {0, 0};
  for (Eigen::Index i = 0; i < H.rows(); ++i) {
    mean[rotation[static_cast<size_t>(i)]] += std::abs(H.coeff(i, i));
    ++count[rotation[static_cast<size_t>(i)]];
  }
  for (int k = 0; k < 2; ++k) mean[k] = count[k] && mean[k] > 0 ? mean[k] / count[k] : 1.0;
  for (Eigen::Index i = 0; i < H.rows(); ++i) {
    double& h = H.coeffRef(i, i);
    h += r * (h != 0 ? std::abs(h) : mean[rotation[static_cast<size_t>(i)]]);
  }
}

/// J = (H + C) B (file comment) on H's own pattern, for an H whose rotation triplets' three
/// columns share one row pattern that holds the triplet's diagonal block (the block Hessians
/// of a model): J's column j of a triplet is sum_i (H + C)(:, i) B(i, j) over the triplet's
/// columns i in order, a translation column is H's. The sums are the sparse product's, in its
/// order, without its copies. False (J untouched) for another H, or one with unsorted rows.
bool jacobian_on_block_pattern(Eigen::SparseMatrix<double>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                               const Eigen::VectorXd& u, const std::vector<Eigen::Index>& rotation_blocks,
                               Eigen::SparseMatrix<double>& J) {
  H.makeCompressed();
  const int* outer = H.outerIndexPtr();
  const int* inner = H.innerIndexPtr();
  for (Eigen::Index k : rotation_blocks) {
    const int length = outer[k + 1] - outer[k];
    for (int c = 1; c < 3; ++c)
      if (outer[k + c + 1] - outer[k + c] != length ||
          !std::equal(inner + outer[k], inner + outer[k + 1], inner + outer[k + c]))
        return false;
    const int* rows = inner + outer[k];
    const int* end = rows + length;
    const auto in_block = [k](int r) { return r >= k && r < k + 3; };
    if (!std::is_sorted(rows, end) || std::count_if(rows, end, in_block) != 3) return false;
  }
  J = H;
  const double* h = H.valuePtr();
  double* values = J.valuePtr();
  for (Eigen::Index k : rotation_blocks) {
    const Eigen::Matrix3d C = -0.5 * skew3(g.segment<3>(k));
    const Eigen::Matrix3d B = left_jacobian(u.segment<3>(k));
    const int length = outer[k + 1] - outer[k];
    for (int p = 0; p < length; ++p) {
      const int r = inner[outer[k] + p];
      const bool in_block = r >= k && r < k + 3;
      double hc[3];
      for (int i = 0; i < 3; ++i) {
        hc[i] = h[outer[k + i] + p];
        if (in_block && r - k != i) hc[i] += C(r - k, i);
      }
      for (int c = 0; c < 3; ++c) {
        double v = hc[0] * B(0, c);
        v += hc[1] * B(1, c);
        v += hc[2] * B(2, c);
        values[outer[k + c] + p] = v;
      }
    }
  }
  return true;
}

/// J = (H + C) B with C = -1/2 [g_theta]x and B = J_l(theta) on rotation triplets, by sparse
/// matrices: any H.
void jacobian_by_sparse_product(const Eigen::SparseMatrix<double>& H, const Eigen::Ref<const Eigen::VectorXd>& g,
                                const Eigen::VectorXd& u, const std::vector<Eigen::Index>& rotation_blocks,
                                Eigen::SparseMatrix<double>& J) {
  const Eigen::Index n = H.rows();
  std::vector<Eigen::Triplet<double>> c, b;
  std::vector<bool> rot(static_cast<size_t>(n), false);
  for (Eigen::Index k : rotation_blocks) {
    const Eigen::Matrix3d C = -0.5 * skew3(g.segment<3>(k));
    const Eigen::Matrix3d B = left_jacobian(u.segment<3>(k));
    for (int i = 0; i < 3; ++i) {
      rot[static_cast<size_t>(k + i)] = true;
      for (int j = 0; j < 3; ++j) {
        if (i != j) c.emplace_back(k + i, k + j, C(i, j));
        b.emplace_back(k + i, k + j, B(i, j));
      }
    }
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (!rot[static_cast<size_t>(i)]) b.emplace_back(i, i, 1.0);
  Eigen::SparseMatrix<double> Cm(n, n), Bm(n, n);
  Cm.setFromTriplets(c.begin(), c.end());
  Bm.setFromTriplets(b.begin(), b.end());
  J = (H + Cm) * Bm;
}

int jacobian_fn(N_Vector uv, N_Vector fu, SUNMatrix Jm, void* data, N_Vector, N_Vector) {
  Session& s = *static_cast<Session*>(data);
  try {
    s.set_state(N_VGetArrayPointer(uv));
    const Eigen::Map<const Eigen::VectorXd> g(N_VGetArrayPointer(fu), s.n);
    s.history.push_back(scaled_max_norm(g, s.fscale));
    if (s.options.use_exact_hessian)
      s.problem.exact_hessian(s.H);
    else
      s.problem.hessian(s.H);
    ++s.jacobian_evaluations;
    if (s.H.rows() != s.n || s.H.cols() != s.n) throw InvariantError("problem Hessian has the wrong size");
    if (s.options.jacobian_regularization > 0) regularize_diagonal(s.H, s.rotation_mask, s.options.jacobian_regularization);
    if (s.rotation_blocks.empty())
      s.J = s.H;
    else if (!jacobian_on_block_pattern(s.H, g, s.u_eigen, s.rotation_blocks, s.J))
      jacobian_by_sparse_product(s.H, g, s.u_eigen, s.rotation_blocks, s.J);
    s.J.makeCompressed();
    if (!Eigen::Map<const Eigen::VectorXd>(s.J.valuePtr(), s.J.nonZeros()).allFinite()) return 1;

    // Copy into the CSC SUNMatrix; a new pattern means a new KLU symbolic analysis.
    const sunindextype nnz = s.J.nonZeros();
    bool same = static_cast<sunindextype>(s.pattern_idx.size()) == nnz &&
                static_cast<Eigen::Index>(s.pattern_ptr.size()) == s.n + 1;
    for (Eigen::Index j = 0; same && j <= s.n; ++j)
      same = s.pattern_ptr[static_cast<size_t>(j)] == s.J.outerIndexPtr()[j];
    for (sunindextype p = 0; same && p < nnz; ++p)
      same = s.pattern_idx[static_cast<size_t>(p)] == s.J.innerIndexPtr()[p];
    if (!same) {
      if (SUNSparseMatrix_NNZ(Jm) < nnz && SUNSparseMatrix_Reallocate(Jm, nnz) != 0)
        throw InvariantError("SUNSparseMatrix_Reallocate failed");
      if (!s.pattern_ptr.empty() && SUNLinSol_KLUReInit(s.LS, Jm, nnz, SUNKLU_REINIT_PARTIAL) != 0)
        throw InvariantError("SUNLinSol_KLUReInit failed");
      s.pattern_ptr.assign(s.J.outerIndexPtr(), s.J.outerIndexPtr() + s.n + 1);
      s.pattern_idx.assign(s.J.innerIndexPtr(), s.J.innerIndexPtr() + nnz);
    }
    sunindextype* ptr = SUNSparseMatrix_IndexPointers(Jm);
    sunindextype* idx = SUNSparseMatrix_IndexValues(Jm);
    sunrealtype* val = SUNSparseMatrix_Data(Jm);
    for (Eigen::Index j = 0; j <= s.n; ++j) ptr[j] = s.J.outerIndexPtr()[j];
    for (sunindextype p = 0; p < nnz; ++p) {
      idx[p] = s.J.innerIndexPtr()[p];
      val[p] = s.J.valuePtr()[p];
    }
    return 0;
  } catch (...) {
    s.error = std::current_exception();
    return -1;
  }
}

void error_handler(int code, const char* module, const char* function, char* msg, void* data) {
  Session& s = *static_cast<Session*>(data);
  if (!s.messages.empty()) s.messages += "; ";
  s.messages += std::string(module ? module : "") + "/" + (function ? function : "") + " (" +
                std::to_string(code) + "): " + (msg ? msg : "");
}

}  // namespace

void KinsolOptions::validate() const {
  using schema::closed;
  using schema::open;
  std::vector<OptionProblem> p;
  check_internal_option("kinsol", "rtol", rtol, open(0), std::nullopt, p);
  check_internal_option("kinsol", "max_iterations", max_iterations, closed(1), std::nullopt, p);
  check_internal_option("kinsol", "scaled_step_tol", scaled_step_tol, open(0), std::nullopt, p);
  check_internal_option("kinsol", "max_newton_step", max_newton_step, open(0), std::nullopt, p);
  check_internal_option("kinsol", "stability_shift", stability_shift, closed(0), std::nullopt, p);
  check_internal_option("kinsol", "jacobian_regularization", jacobian_regularization, closed(0), std::nullopt, p);
  throw_option_problems(p);
}

KinsolSolver::KinsolSolver(const KinsolOptions& options) : options_((options.validate(), options)) {}

SolveResult KinsolSolver::solve(MinimizationProblem& problem, int max_iterations) {
  const auto t0 = std::chrono::steady_clock::now();
  TANGLE_CHECK(max_iterations >= 1, "KINSOL solve with fewer than one iteration");
  const KinsolOptions& o = options_;
  const double F = problem.force_scale(), L = problem.length_scale();
  TANGLE_CHECK(F > 0.0 && std::isfinite(F), "problem force_scale() must be finite and > 0");
  TANGLE_CHECK(L > 0.0 && std::isfinite(L), "problem length_scale() must be finite and > 0");

  Session s(problem, o);
  s.fscale = problem.dof_force_scales();
  s.rotation_blocks = problem.rotation_blocks();
  s.rotation_mask = problem.rotation_mask();
  const Eigen::VectorXd lscale = problem.dof_length_scales();
  const Eigen::Index n = s.n;
  SolveResult res;

  problem.save();  // the start state S0; state(u) = S0 retracted by u
  std::string failure;  // "" while everything succeeds
  auto check = [&](int flag, const char* call) {
    if (flag != 0 && failure.empty()) failure = std::string(call) + " returned " + std::to_string(flag);
    return flag == 0;
  };
  long kin_flag = 0;
  bool ran = false;

  if (n > 0 && check(SUNContext_Create(nullptr, &s.ctx), "SUNContext_Create")) {
    s.u = N_VNew_Serial(n, s.ctx);
    s.uscale = N_VNew_Serial(n, s.ctx);
    s.fscale_v = N_VNew_Serial(n, s.ctx);
    SparseCholesky::SparseMatrix H0;
    problem.exact_hessian(H0);  // size estimate of the Jacobian (the rotation blocks are added)
    const sunindextype nnz0 = std::max<sunindextype>(H0.nonZeros() + 9 * static_cast<sunindextype>(s.rotation_blocks.size()), n);
    s.Jmat = SUNSparseMatrix(n, n, nnz0, CSC_MAT, s.ctx);
    if (!s.u || !s.uscale || !s.fscale_v || !s.Jmat) {
      failure = "SUNDIALS vector or matrix allocation failed";
    } else {
      N_VConst(0.0, s.u);
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(s.uscale), n) = lscale.cwiseInverse();
      Eigen::Map<Eigen::VectorXd>(N_VGetArrayPointer(s.fscale_v), n) = s.fscale.cwiseInverse();
      s.LS = SUNLinSol_KLU(s.u, s.Jmat, s.ctx);
      s.kmem = KINCreate(s.ctx);
      if (!s.LS || !s.kmem) failure = "SUNLinSol_KLU or KINCreate failed";
    }
    if (failure.empty() && check(KINSetErrHandlerFn(s.kmem, error_handler, &s), "KINSetErrHandlerFn") &&
        check(KINSetPrintLevel(s.kmem, 0), "KINSetPrintLevel") &&
        check(KINInit(s.kmem, residual_fn, s.u), "KINInit") &&
        check(KINSetUserData(s.kmem, &s), "KINSetUserData") &&
        check(KINSetLinearSolver(s.kmem, s.LS, s.Jmat), "KINSetLinearSolver") &&
        check(KINSetJacFn(s.kmem, jacobian_fn), "KINSetJacFn") &&
        check(KINSetMaxSetupCalls(s.kmem, 1), "KINSetMaxSetupCalls") &&
        check(KINSetFuncNormTol(s.kmem, o.rtol), "KINSetFuncNormTol") &&
        check(KINSetScaledStepTol(s.kmem, o.scaled_step_tol), "KINSetScaledStepTol") &&
        check(KINSetNumMaxIters(s.kmem, max_iterations), "KINSetNumMaxIters") &&
        check(KINSetMaxNewtonStep(s.kmem, o.max_newton_step), "KINSetMaxNewtonStep")) {
      kin_flag = KINSol(s.kmem, s.u, KIN_LINESEARCH, s.uscale, s.fscale_v);
      ran = true;
      long v = 0;
      if (check(KINGetNumNonlinSolvIters(s.kmem, &v), "KINGetNumNonlinSolvIters")) res.iterations = static_cast<int>(v);
    }
  }
  if (s.error) std::rethrow_exception(s.error);  // an exception from the problem

  // Final state: KINSOL's last iterate (the start if KINSOL never ran).
  Eigen::VectorXd g;
  if (ran) {
    s.set_state(N_VGetArrayPointer(s.u));
  } else {
    problem.restore();
  }
  problem.gradient(g);
  res.function_evaluations = static_cast<int>(s.residual_evaluations) + 1;
  res.linear_solves = static_cast<int>(s.jacobian_evaluations);
  res.energy = problem.energy();
  res.residual = n ? g.cwiseAbs().maxCoeff() : 0.0;
  res.scaled_residual = scaled_max_norm(g, s.fscale);
  res.residual_history = s.history;
  res.residual_history.push_back(res.scaled_residual);

  const bool kin_ok = ran && (kin_flag == KIN_SUCCESS || kin_flag == KIN_INITIAL_GUESS_OK ||
                              kin_flag == KIN_STEP_LT_STPTOL);
  const bool small = std::isfinite(res.scaled_residual) && res.scaled_residual <= o.rtol * (1.0 + 1e-12);
  std::ostringstream why;
  if (n == 0) {
    res.converged = true;
    res.reason = "no degrees of freedom";
  } else if (!failure.empty()) {
    res.reason = "SUNDIALS set-up failed";
    why << failure;
  } else if (kin_ok && small) {
    res.converged = true;
    res.reason = std::string("KINSOL ") + flag_name(kin_flag) + ", residual below tolerance";
  } else {
    res.reason = std::string("KINSOL ") + flag_name(kin_flag) + (kin_ok ? " but residual above tolerance" : "");
    why << "KINSOL returned " << flag_name(kin_flag) << " (" << kin_flag << ")";
    if (!s.messages.empty()) why << ": " << s.messages;
    if (kin_flag == KIN_LINSOLV_NO_RECOVERY || kin_flag == KIN_LSETUP_FAIL || kin_flag == KIN_LSOLVE_FAIL) {
      long lflag = 0;
      if (KINGetLastLinFlag(s.kmem, &lflag) == 0) {
        char* name = KINGetLinReturnFlagName(lflag);
        why << "; linear solver flag " << (name ? name : "?") << " (" << lflag << ")";
        std::free(name);
      }
    }
  }
  if (!res.converged && n > 0) {
    why << "; scaled residual " << res.scaled_residual << " (tolerance " << o.rtol << "), largest at "
        << dominant_dofs(problem, g, s.fscale);
    res.diagnosis = why.str();
  }
  if (res.converged && o.check_stability && n > 0) {
    std::string diag;
    res.stability = check_stability(problem, stability_cholesky_, o.stability_shift, &diag);
    if (res.stability == Stability::Unstable) res.diagnosis = diag;
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace tangle
