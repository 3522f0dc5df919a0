#pragma once
// The Model as a MinimizationProblem over the free dofs of a system (docs/design.md §6.7): the
// state is the System's Spheres, the energy, gradient and Hessian are the Model's (friction in
// its incremental Huber form, F_n lagged, anchors at the Model's increment start), restricted
// to the free dofs of a DofMask (clamped and driven spheres are moved by the caller and removed
// from the system).
//
// Hessians
// - exact_hessian(): the Model's Hessian restricted to the free dofs (unprojected).
// - hessian() (for steps): the exact Hessian with each term's positive-semidefinite projection
//   (Model::add_projection): the geometric part of every compressed normal contact removed
//   (models/sphere_contact.hpp). The friction blocks are left exact: the Huber potential is
//   convex in the spring xi, and the terms from the rotation of the contact frame are O(|xi|/r)
//   smaller. Bonds are left exact (their indefiniteness under compression is physical
//   buckling). Whatever indefiniteness is left, the Newton minimiser's shift-and-retry handles.
//
// Scales: force_scale and length_scale are given by the caller (see default_scales()).
// describe_dof(): "particle B sphere 12 (#67) x" or "... rotation y".
#include <string>
#include <vector>

#include "models/dofs.hpp"
#include "models/model.hpp"
#include "solvers/minimization_problem.hpp"

namespace tangle {

/// Typical force and length of a system: with contact, F = K_n d and L = d (the normal force at
/// an overlap of one diameter, d the smallest sphere diameter); without contact, the bending
/// force of a bond, the mean over the bonds of (k_b1 + k_b2) / (2 r0), and L = d.
struct ProblemScales {
  double force = 1;   ///< [N]
  double length = 1;  ///< [m]
};
ProblemScales default_scales(const System& system, const Model& model);

class ModelProblem : public MinimizationProblem {
 public:
  /// The mask must fix whole spheres. The model's contacts may change between solves (a new
  /// search), not during one.
  ModelProblem(System& system, Model& model, const DofMask& mask, ProblemScales scales);

  Index size() const override { return mask_.free_count(); }
  double energy() override;
  void gradient(Vector& g) override;
  void hessian(SparseMatrix& H) override;
  void exact_hessian(SparseMatrix& H) override;
  void apply_step(const Vector& du) override;
  void save() override;
  void restore() override;
  double force_scale() const override { return scales_.force; }
  double length_scale() const override { return scales_.length; }
  std::vector<Index> rotation_blocks() const override { return rotation_blocks_; }
  std::string describe_dof(Index i) const override;

  /// Region of the solution: every free sphere centre within `bound` [m] of `start` (one
  /// position per sphere, kept by the caller while the bound is set); left_region() is true
  /// outside it.
  void set_motion_bound(const std::vector<Vec3>& start, double bound);
  /// No region (the default).
  void clear_motion_bound() { bound_start_ = nullptr; }
  bool left_region() const override;
  /// Global dof index of free dof i.
  int global_dof(Index i) const { return mask_.free_dofs()[static_cast<std::size_t>(i)]; }
  /// Full gradient (all 6N dofs, prescribed ones included) at the current state.
  Eigen::VectorXd full_gradient() const;
  /// "particle B sphere 12 (#67)".
  std::string sphere_name(int sphere) const;

 private:
  /// H <- the free rows and columns of full_ (full_'s storage may be exchanged with H's).
  void restrict_full(SparseMatrix& H);

  System& system_;
  Model& model_;
  const DofMask& mask_;
  ProblemScales scales_;
  std::vector<Index> rotation_blocks_;
  std::vector<Vec3> saved_x_;
  std::vector<Quat> saved_q_;
  Eigen::SparseMatrix<double> full_;  // reused storage of the Model's Hessian
  const std::vector<Vec3>* bound_start_ = nullptr;  // motion bound: none when null
  double bound_ = 0;                                // [m]
};

/// Clears the problem's motion bound (ModelProblem::set_motion_bound) when it leaves scope.
struct MotionBoundScope {
  ModelProblem& problem;
  ~MotionBoundScope() { problem.clear_motion_bound(); }
};

}  // namespace tangle
