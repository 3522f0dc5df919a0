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
#include <cmath>
#include <limits>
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
  /// The size of the boundary that may change while it is in use, a rod's radius (0 for a
  /// plane) [m]: contacts are searched again when it changes.
  virtual double extent() const { return 0; }
  /// Sets what extent() gives (a checkpoint read back). A plane has no size: InputError for
  /// anything but 0.
  virtual void set_extent(double extent);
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

/// A vertical rod of radius R_c, the claws: a cylinder with axis along z through (x, y),
/// without end above and, below, either without end too or ending in a hemisphere of radius
/// R_c centred at the tip p_t = (x, y, z_b) (lowered into a pile, it can then push down on it).
/// Side (sphere centre x at or above the tip): with h the horizontal offset of x from the
/// axis, rho = |h|, u = h / rho: delta = r + R_c - rho, n = u (e_x on the axis, where it is
/// undefined), dn/dx = (P_h - u u^T) / rho with P_h = diag(1, 1, 0); friction projector P_h.
/// End (x below the tip): with e = x - p_t: delta = r + R_c - |e|, n = e / |e|,
/// dn/dx = (I - n n^T) / |e|; friction projector I. At z = z_b both give the same delta and n
/// (the energy is C1 there; dn/dx gains e_z e_z^T / rho below).
/// d_eff = 2 d D / (d + D), D = 2 R_c (the rod as a sphere of its diameter across its axis,
/// the stiffer principal direction; on the end, exactly a sphere of diameter D).
/// Friction reference point: the tip, or (x, y, 0) for a rod without end below.
class Rod : public Boundary {
 public:
  /// bottom = z_b [m], -infinity for a rod without end below. InputError unless x, y, radius
  /// are finite, radius > 0 and bottom < infinity.
  Rod(std::string name, double x, double y, double radius, double bottom = -std::numeric_limits<double>::infinity());
  const char* kind() const override { return "rod"; }
  BoundaryContact contact(const Vec3& x, double r) const override;
  double overlap(const Vec3& x, double r) const override;
  Mat3 normal_derivative(const Vec3& x) const override;
  double effective_diameter(double r) const override { return tangle::effective_diameter(r, radius_); }
  /// Moves the axis by (d_x, d_y) and the tip by d (moving along its axis leaves a rod without
  /// end below as it is).
  void translate(const Vec3& d) override {
    axis_ += Vec3(d.x(), d.y(), 0);
    bottom_ += d.z();
  }
  /// The friction reference point: the tip, or the axis point at z = 0 without end below [m].
  Vec3 position() const override { return std::isfinite(bottom_) ? Vec3(axis_.x(), axis_.y(), bottom_) : axis_; }
  void set_position(const Vec3& p) override {
    axis_ = Vec3(p.x(), p.y(), 0);
    if (std::isfinite(bottom_)) bottom_ = p.z();
  }
  std::unique_ptr<Boundary> clone() const override { return std::make_unique<Rod>(*this); }
  Vec3 axis() const { return axis_; }  ///< the axis point at z = 0
  double radius() const { return radius_; }
  double extent() const override { return radius_; }
  void set_extent(double radius) override { set_radius(radius); }
  /// A rod that grows in place (claws created inside a pile); InputError unless radius > 0.
  void set_radius(double radius);
  double bottom() const { return bottom_; }  ///< z_b of the tip [m]; -infinity: no end below

 private:
  Vec3 horizontal_offset(const Vec3& x) const { return Vec3(x.x() - axis_.x(), x.y() - axis_.y(), 0); }
  bool below_tip(const Vec3& x) const { return x.z() < bottom_; }
  Vec3 axis_;  // (x, y, 0)
  double radius_;
  double bottom_;
};

// ---- normal contact of a sphere (radius r at x) with a boundary --------------------------

/// E(delta) [J].
double boundary_normal_energy(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);
/// Gradient [dE/dx, dE/dtheta] = [-F_n n, 0] [N, N m].
Vec6 boundary_normal_gradient(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);
/// Hessian: translation block F_n' n n^T - F_n dn/dx [N/m], rest zero.
Mat6 boundary_normal_hessian(const NormalLaw& law, const Boundary& b, const Vec3& x, double r);

}  // namespace tangle
