#pragma once
// Global degrees of freedom of the quasi-static path and their reduction to the free ones.
// Sphere i owns dofs [6i, 6i+6): position increment (3) then left incremental rotation
// vector theta (3), R <- exp([theta]x) R. Clamped or driven dofs are constraints: the solver
// prescribes them (moves those spheres itself) and removes them from the system with a
// DofMask; they are never penalty springs.
#include <Eigen/Sparse>
#include <vector>

#include "src/core/state.hpp"

namespace tangle {

constexpr int kDofsPerSphere = 6;

class DofMask {
 public:
  explicit DofMask(std::size_t sphere_count);  ///< every dof free

  void fix_sphere(int sphere);     ///< prescribe all 6 dofs of a sphere (clamp or drive)
  void fix_dof(int dof);           ///< prescribe one global dof
  bool is_free(int dof) const { return free_index_[dof] >= 0; }
  int free_count() const { return static_cast<int>(free_dofs_.size()); }
  int dof_count() const { return static_cast<int>(free_index_.size()); }
  /// Sorted global indices of the free dofs (index in the reduced system -> global dof).
  const std::vector<int>& free_dofs() const { return free_dofs_; }

  /// Entries of a global vector at the free dofs.
  Eigen::VectorXd restrict(const Eigen::VectorXd& global) const;
  /// Global vector with `reduced` at the free dofs and 0 at the prescribed ones.
  Eigen::VectorXd expand(const Eigen::VectorXd& reduced) const;
  /// Rows and columns of the free dofs (keeps the storage: full in, full out; the row
  /// order within each column is kept, so sorted in, sorted out).
  Eigen::SparseMatrix<double> restrict(const Eigen::SparseMatrix<double>& global) const;
  /// Same, into `out` (another matrix; its storage is reused).
  void restrict(const Eigen::SparseMatrix<double>& global, Eigen::SparseMatrix<double>& out) const;

 private:
  void rebuild();
  std::vector<int> free_index_;  // global dof -> reduced index, -1 if prescribed
  std::vector<int> free_dofs_;
};

/// Apply a global increment: x_i += dq[6i..6i+3), q_i <- exp(dq[6i+3..6i+6)) q_i (normalised).
void apply_increment(Spheres& s, const Eigen::VectorXd& dq);

}  // namespace tangle
