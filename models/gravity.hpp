#pragma once
// Gravity (docs/design.md §3.3): a dead load. E = -sum_i m_i g . x_i [J]; gradient
// dE/dx_i = -m_i g [N]; Hessian zero.
#include "models/term.hpp"

namespace tangle {

/// Potential energy -m g.x [J] of one sphere.
inline double gravity_energy(double m, const Vec3& g, const Vec3& x) { return -m * g.dot(x); }
/// Gradient [dE/dx, dE/dtheta] = [-m g, 0] [N, N m].
inline Vec6 gravity_gradient(double m, const Vec3& g) {
  Vec6 out = Vec6::Zero();
  out.head<3>() = -m * g;
  return out;
}

class GravityTerm : public Term {
 public:
  explicit GravityTerm(const Vec3& g) : g_(g) {}
  std::vector<std::string> names() const override { return {"gravity"}; }
  void add_sphere_forces(const Spheres& s, std::size_t i, double, Vec3& f, Vec3&, ForceBuffers&) override {
    f += s.mass[i] * g_;
  }
  void add_energy(const Spheres& s, const IncrementStart&, double& e) const override {
    for (std::size_t i = 0; i < s.size(); ++i) e += gravity_energy(s.mass[i], g_, s.x[i]);
  }
  void add_gradient(const Spheres& s, const IncrementStart&, Eigen::VectorXd& g) const override {
    for (std::size_t i = 0; i < s.size(); ++i) g.segment<6>(kDofsPerSphere * i) += gravity_gradient(s.mass[i], g_);
  }
  void compute_hessian(const Spheres&, const IncrementStart&, int, std::vector<std::pair<int, int>>&) const override {}
  void scatter_hessian(BlockAssembler&, BlockAssembler::Columns) const override {}

 private:
  Vec3 g_;  ///< [m/s^2]
};

}  // namespace tangle
