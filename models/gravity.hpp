#pragma once
// Gravity: E = -sum_i m_i g . x_i [J]; gradient dE/dx_i = -m_i g [N]; Hessian zero.
#include <vector>

#include "src/core/types.hpp"

namespace tangle {

/// Potential energy -m g.x [J] of one sphere.
inline double gravity_energy(double m, const Vec3& g, const Vec3& x) { return -m * g.dot(x); }
/// Gradient [dE/dx, dE/dtheta] = [-m g, 0] [N, N m].
inline Vec6 gravity_gradient(double m, const Vec3& g) {
  Vec6 out = Vec6::Zero();
  out.head<3>() = -m * g;
  return out;
}

}  // namespace tangle
