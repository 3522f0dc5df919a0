#pragma once
// The abstract problem driven by the quasi-static solvers (NewtonMinimizer, KinsolSolver):
// find a state where the gradient of an (incremental) potential over the free degrees of
// freedom vanishes, preferably a minimum.
//
// Conventions
// - A problem has n = size() degrees of freedom. Each is either a translation component
//   (units: length) or a component of an incremental LEFT rotation vector theta
//   (dimensionless), R <- exp([theta]x) R. Rotation components come in consecutive triplets;
//   rotation_blocks() lists the index of the first component of each triplet.
// - Every query is at the CURRENT state. The rotation unknowns are evaluated at theta = 0:
//   after apply_step() the problem's orientations hold the rotation and the next
//   gradient/Hessian are again derivatives with respect to a fresh left perturbation.
// - gradient(): g_i = dE/du_i at u = 0. For a rotation triplet this is the left gradient
//   (the negative of the torque about the world axes).
// - hessian(): the symmetric matrix used to compute steps; a problem may project it to be
//   positive semidefinite (e.g. per term), so it need not be the exact second derivative.
// - exact_hessian(): the unprojected symmetric second derivative of E(exp-perturbed state)
//   at u = 0 (for a rotation triplet: d^2/dtheta^2 E(exp([theta])R) at theta = 0). Used for
//   the stability check of an equilibrium and as the Jacobian core by KINSOL.
// - apply_step(du): the retraction. Translations add; rotations compose as
//   R <- exp([du_theta]x) R. Called with the full vector of size().
// - save()/restore(): one saved copy of the state (a line search saves before trying a
//   step and restores on rejection). restore() may be called several times per save().
// - force_scale() (units of force) and length_scale() (units of length) make the solvers'
//   criteria dimensionless; see dof_force_scales()/dof_length_scales().
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace tangle {

class MinimizationProblem {
 public:
  using Index = Eigen::Index;
  using Vector = Eigen::VectorXd;
  using SparseMatrix = Eigen::SparseMatrix<double>;  // column-major, int indices

  virtual ~MinimizationProblem() = default;

  /// Number of free degrees of freedom.
  virtual Index size() const = 0;
  /// Energy at the current state.
  virtual double energy() = 0;
  /// Gradient at the current state; g is resized to size().
  virtual void gradient(Vector& g) = 0;
  /// Symmetric (possibly PSD-projected) Hessian at the current state, for steps. H is
  /// size() x size(); both triangles must be stored (solvers read the lower one).
  virtual void hessian(SparseMatrix& H) = 0;
  /// Exact, unprojected symmetric Hessian at the current state. Default: hessian().
  virtual void exact_hessian(SparseMatrix& H) { hessian(H); }
  /// Retraction: move the current state by du (translations add, rotations compose).
  virtual void apply_step(const Vector& du) = 0;
  /// Save the current state (one slot).
  virtual void save() = 0;
  /// Return to the last saved state.
  virtual void restore() = 0;

  /// Typical force (N): residual tolerances are relative to it. Must be > 0.
  virtual double force_scale() const = 0;
  /// Typical displacement (m): step scaling. Must be > 0.
  virtual double length_scale() const = 0;

  /// First index of each rotation triplet (default: none, all dofs are translations).
  virtual std::vector<Index> rotation_blocks() const { return {}; }
  /// Human-readable name of a dof for diagnoses, e.g. "sphere 12 rotation y".
  virtual std::string describe_dof(Index i) const { return "dof " + std::to_string(i); }
  /// Whether the current state lies outside the region where the caller seeks the solution
  /// (e.g. beyond a motion bound about a load increment's start). A minimiser checks it after
  /// every step it accepts and stops, unconverged, with SolveResult::left_region. Default: no
  /// region.
  virtual bool left_region() const { return false; }

  // ---- Non-virtual helpers derived from the above -------------------------------------

  /// true for the components of rotation triplets.
  std::vector<bool> rotation_mask() const {
    std::vector<bool> mask(static_cast<size_t>(size()), false);
    for (Index b : rotation_blocks())
      for (Index k = 0; k < 3; ++k) mask[static_cast<size_t>(b + k)] = true;
    return mask;
  }
  /// Per-dof generalised force scale: force_scale() for translations,
  /// force_scale() * length_scale() (a moment) for rotations.
  Vector dof_force_scales() const {
    const std::vector<bool> rot = rotation_mask();
    Vector s(size());
    for (Index i = 0; i < size(); ++i)
      s[i] = rot[static_cast<size_t>(i)] ? force_scale() * length_scale() : force_scale();
    return s;
  }
  /// Per-dof generalised length scale: length_scale() for translations, 1 rad for rotations.
  Vector dof_length_scales() const {
    const std::vector<bool> rot = rotation_mask();
    Vector s(size());
    for (Index i = 0; i < size(); ++i) s[i] = rot[static_cast<size_t>(i)] ? 1.0 : length_scale();
    return s;
  }
};

/// Stability of a converged equilibrium (positive definiteness of the exact Hessian).
enum class Stability { NotChecked, Stable, Unstable };

inline const char* to_string(Stability s) {
  switch (s) {
    case Stability::Stable: return "stable";
    case Stability::Unstable: return "unstable";
    default: return "not checked";
  }
}

/// Outcome of one solve, shared by NewtonMinimizer and KinsolSolver.
struct SolveResult {
  bool converged = false;
  std::string reason;           ///< why the solver stopped (success or failure)
  int iterations = 0;           ///< accepted nonlinear iterations (steps taken)
  int chord_steps = 0;          ///< of them, steps on a kept factorisation (NewtonOptions::reuse_factorization)
  int linear_solves = 0;        ///< Newton systems solved (one per iteration; see the solver for factorisation counts)
  int shifts = 0;               ///< diagonal shifts added to make a factorisation succeed
  int function_evaluations = 0; ///< gradient (residual) evaluations
  int steepest_descent_steps = 0;  ///< steps along -M^-1 g instead of the Newton direction
  double residual = 0.0;        ///< max_i |g_i| of the unregularised gradient at the end
  double scaled_residual = 0.0; ///< max_i |g_i| / dof_force_scales()_i at the end
  double energy = 0.0;          ///< energy at the end
  double wall_seconds = 0.0;
  Stability stability = Stability::NotChecked;
  std::vector<double> residual_history;  ///< scaled residual at each iterate, first to last
  std::string diagnosis;        ///< on failure or instability: what and where (dominant dofs)
  bool left_region = false;     ///< stopped because the state left the problem's region
};

/// max_i |g_i| / scale_i.
inline double scaled_max_norm(const Eigen::VectorXd& g, const Eigen::VectorXd& scale) {
  return g.size() == 0 ? 0.0 : (g.array().abs() / scale.array()).maxCoeff();
}

/// "sphere 3 x (2.1e-3), sphere 3 rotation z (...)": the `count` dofs with the largest
/// |v_i| / scale_i, with the raw values, for diagnoses.
inline std::string dominant_dofs(const MinimizationProblem& problem, const Eigen::VectorXd& v,
                                 const Eigen::VectorXd& scale, int count = 3) {
  std::vector<Eigen::Index> idx(static_cast<size_t>(v.size()));
  for (Eigen::Index i = 0; i < v.size(); ++i) idx[static_cast<size_t>(i)] = i;
  const size_t k = std::min(idx.size(), static_cast<size_t>(std::max(count, 0)));
  auto key = [&](Eigen::Index i) {
    const double r = std::abs(v[i]) / scale[i];
    return std::isnan(r) ? std::numeric_limits<double>::infinity() : r;  // NaN first
  };
  std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx.end(),
                    [&](Eigen::Index a, Eigen::Index b) { return key(a) > key(b); });
  std::ostringstream os;
  os.precision(3);
  for (size_t j = 0; j < k; ++j) {
    if (j) os << ", ";
    os << problem.describe_dof(idx[j]) << " (" << v[idx[j]] << ")";
  }
  return os.str();
}

}  // namespace tangle
