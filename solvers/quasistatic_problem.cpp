#include "solvers/quasistatic_problem.hpp"

#include <algorithm>
#include <cmath>

#include "src/core/errors.hpp"

namespace tangle {

ProblemScales default_scales(const System& system, const Model& model) {
  ProblemScales sc;
  double d = HUGE_VAL;
  for (double r : system.spheres.radius) d = std::min(d, 2 * r);
  sc.length = std::isfinite(d) ? d : 1.0;
  if (model.has_contact() || model.has_boundaries()) {
    sc.force = model.normal_law().K_n * sc.length;
  } else if (!system.bonds.empty()) {
    double sum = 0;
    for (const Bond& b : system.bonds) sum += 0.5 * (b.k_b1 + b.k_b2) / b.r0;
    sc.force = sum / double(system.bonds.size());
  }
  if (!(sc.force > 0) || !std::isfinite(sc.force)) sc.force = 1.0;
  return sc;
}

ModelProblem::ModelProblem(System& system, Model& model, const DofMask& mask, ProblemScales scales)
    : system_(system), model_(model), mask_(mask), scales_(scales) {
  TANGLE_CHECK(mask.dof_count() == int(kDofsPerSphere * system.spheres.size()), "dof mask does not fit the system");
  const std::vector<int>& free = mask.free_dofs();
  for (std::size_t k = 0; k < free.size(); ++k) {
    const int local = free[k] % kDofsPerSphere;
    TANGLE_CHECK(local != 0 || (k + 5 < free.size() && free[k + 5] == free[k] + 5),
                 "the dof mask must fix whole spheres");
    if (local == 3) rotation_blocks_.push_back(Index(k));
  }
}

double ModelProblem::energy() { return model_.energy(system_.spheres); }

Eigen::VectorXd ModelProblem::full_gradient() const { return model_.gradient(system_.spheres); }

void ModelProblem::gradient(Vector& g) { g = mask_.restrict(full_gradient()); }

void ModelProblem::exact_hessian(SparseMatrix& H) {
  model_.hessian(system_.spheres, full_);
  restrict_full(H);
}

void ModelProblem::hessian(SparseMatrix& H) {
  model_.hessian(system_.spheres, full_);
  model_.add_projection(system_.spheres, full_);
  restrict_full(H);
}

void ModelProblem::restrict_full(SparseMatrix& H) {
  // With every dof free the restriction is the matrix itself: hand its storage over (and
  // take H's for the next assembly) instead of copying it.
  if (mask_.free_count() == mask_.dof_count()) H.swap(full_);
  else mask_.restrict(full_, H);
}

void ModelProblem::apply_step(const Vector& du) { apply_increment(system_.spheres, mask_.expand(du)); }

void ModelProblem::set_motion_bound(const std::vector<Vec3>& start, double bound) {
  TANGLE_CHECK(start.size() == system_.spheres.size() && bound > 0, "motion bound needs a start per sphere and a bound > 0");
  bound_start_ = &start;
  bound_ = bound;
}

bool ModelProblem::left_region() const {
  if (!bound_start_) return false;
  const Spheres& s = system_.spheres;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (mask_.is_free(kDofsPerSphere * static_cast<int>(i)) && ((*bound_start_)[i] - s.x[i]).norm() > bound_) return true;
  return false;
}

void ModelProblem::save() {
  saved_x_ = system_.spheres.x;
  saved_q_ = system_.spheres.q;
}

void ModelProblem::restore() {
  TANGLE_CHECK(saved_x_.size() == system_.spheres.size(), "restore() without save()");
  system_.spheres.x = saved_x_;
  system_.spheres.q = saved_q_;
}

std::string ModelProblem::sphere_name(int i) const {
  const int p = system_.spheres.particle[i];
  const Particle& part = system_.particles[p];
  return "particle " + part.name + " sphere " + std::to_string(i - part.first_sphere) + " (#" + std::to_string(i) + ")";
}

std::string ModelProblem::describe_dof(Index i) const {
  const int g = global_dof(i);
  static const char* names[6] = {"x", "y", "z", "rotation x", "rotation y", "rotation z"};
  return sphere_name(g / kDofsPerSphere) + " " + names[g % kDofsPerSphere];
}

}  // namespace tangle
