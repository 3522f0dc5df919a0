#pragma once
// Boundaries (docs/design.md §3.3): prescribed rigid bodies the spheres touch, behind one
// interface, so that their normal contact and friction are written once (boundary_term.cpp)
// whatever their shape. A boundary gives, seen from a sphere of radius r at x: the overlap
// delta, the unit normal n (boundary -> sphere centre) and its derivative dn/dx, the effective
// diameter of the normal law and the reference point and projector of the friction law
// (friction.hpp, BoundaryContact). A moving boundary is translated by the solver that drives
// it, at its `velocity`.
//
// The normal contact of any boundary, with F_n = F(delta) of the normal law:
//   E = E(delta),   dE/dx = -F_n n,   d2E/dx2 = F_n' n n^T - F_n dn/dx   [J, N, N/m].
#include <memory>
#include <string>

#include "models/contact_normal.hpp"
#include "models/friction.hpp"

namespace tangle {

class Boundary {
 public:
  explicit Boundary(std::string name) : name_(std::move(name)) {}
  virtual ~Boundary() = default;

  const std::string& name() const { return name_; }
  /// "wall", "rod": the kind, as the run log lists it.
  virtual const char* kind() const = 0;
  /// The boundary seen from a sphere at x of radius r: reference point, projector, velocity,
  /// normal and overlap.
  virtual BoundaryContact contact(const Vec3& x, double r) const = 0;
  /// Overlap delta [m] with a sphere at x of radius r (negative when apart).
  virtual double overlap(const Vec3& x, double r) const = 0;
  /// dn/dx [1/m] at a sphere centre x (zero for a plane).
  virtual Mat3 normal_derivative(const Vec3& x) const = 0;
  /// Effective diameter of the normal law with a sphere of radius r [m].
  virtual double effective_diameter(double r) const = 0;
  /// Moves the boundary rigidly by d [m].
  virtual void translate(const Vec3& d) = 0;
  /// A point moving with the boundary (how far it has moved tells when to search contacts again) [m].
  virtual Vec3 position() const = 0;
  /// Puts the boundary where position() was p (a checkpoint read back).
  virtual void set_position(const Vec3& p) = 0;
  virtual std::unique_ptr<Boundary> clone() const = 0;

  bool active = true;             ///< an inactive (removed) boundary touches nothing
  Vec3 velocity = Vec3::Zero();   ///< prescribed velocity [m/s] (damping, explicit friction)

 private:
  std::string name_;
};

/// A plane through `point` with unit normal m into the free side: delta = r - (x - point).m,
/// d_eff = 2 d = 4 r (a plane is a sphere of infinite diameter, as LAMMPS `fix wall/gran`).
/// Friction: reference point = point, projector A = m m^T.
class Wall : public Boundary {
 public:
  Wall(std::string name, const Vec3& point, const Vec3& normal);  ///< normal normalised; InputError if zero
  const char* kind() const override { return "wall"; }
  BoundaryContact contact(const Vec3& x, double r) const override;
  double overlap(const Vec3& x, double r) const override { return r - (x - point_).dot(normal_); }
  Mat3 normal_derivative(const Vec3&) const override { return Mat3::Zero(); }
  double effective_diameter(double r) const override { return 4 * r; }
  void translate(const Vec3& d) override { point_ += d; }
  Vec3 position() const override { return point_; }
  void set_position(const Vec3& p) override { point_ = p; }
  std::unique_ptr<Boundary> clone() const override { return std::make_unique<Wall>(*this); }
  const Vec3& point() const { return point_; }
  const Vec3& normal() const { return normal_; }

 private:
  Vec3 point_, normal_;
};

/// A vertical cylinder (axis along z through (x, y)) of radius R_c, the claws: with h the
/// horizontal offset of the sphere centre from the axis, rho = |h|, u = h / rho:
/// delta = r + R_c - rho, n = u (e_x on the axis, where it is undefined),
/// dn/dx = (P_h - u u^T) / rho with P_h = diag(1, 1, 0), d_eff = 2 d D / (d + D), D = 2 R_c
/// (the rod as a sphere of its diameter across its axis, the stiffer principal direction).
/// Friction: reference point (x, y, 0), projector P_h.
class Rod : public Boundary {
 public:
  Rod(std::string name, double x, double y, double radius);  ///< InputError unless finite, radius > 0
  const char* kind() const override { return "rod"; }
  BoundaryContact contact(const Vec3& x, double r) const override;
  double overlap(const Vec3& x, double r) const override;
  Mat3 normal_derivative(const Vec3& x) const override;
  double effective_diameter(double r) const override { return tangle::effective_diameter(r, radius_); }
  void translate(const Vec3& d) override { axis_ += Vec3(d.x(), d.y(), 0); }
  Vec3 position() const override { return axis_; }
  void set_position(const Vec3& p) override { axis_ = Vec3(p.x(), p.y(), 0); }
  std::unique_ptr<Boundary> clone() const override { return std::make_unique<Rod>(*this); }
  Vec3 axis() const { return axis_; }  ///< the axis point at z = 0
  double radius() const { return radius_; }

 private:
  Vec3 horizontal_offset(const Vec3& x) const { return Vec3(x.x() - axis_.x(), x.y() - axis_.y(), 0); }
  Vec3 axis_;  // (x, y, 0)
  double radius_;
};

// ---- normal contact of a sphere (radius r at x) with a boundary --------------------------

/// E(delta) [J].
double boundary_normal_energy(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);
/// Gradient [dE/dx, dE/dtheta] = [-F_n n, 0] [N, N m].
Vec6 boundary_normal_gradient(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);
/// Hessian: translation block F_n' n n^T - F_n dn/dx [N/m], rest zero.
Mat6 boundary_normal_hessian(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);

}  // namespace tangle
