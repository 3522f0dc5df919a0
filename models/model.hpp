#pragma once
// The mechanical model of a scene: the sum of the terms it uses (DESIGN 1, 3), evaluated
// for the explicit path (forces and torques, with contact damping and friction history) and
// for the quasi-static path (energy, gradient, sparse Hessian, friction in its incremental
// Huber form relative to an increment start).
//
// Terms (term_names()): "bond" if the system has bonds; "contact_normal" if spheres of two
// particles, or of one particle (self-contact), can touch; "friction" if mu > 0 and there is
// any contact (sphere-sphere, wall or rod); "wall", "rod", "gravity" if the scene has them. Contact damping (explicit only, not
// an energy term) is on when restitution < 1 (has_damping()).
//
// Contacts come as a candidate pair list (i < j, may_contact true), and their history as a
// ContactHistory kept parallel to that list (rebind() it whenever the list is rebuilt).
// Global dofs and reduction: see dofs.hpp. Forces are world-frame, torques world-frame about
// the sphere centre. The Model keeps a reference to the System (bonds, particles, exclusions),
// which must outlive it; the state (Spheres) is passed to every evaluation. The explicit
// friction cap uses the elastic normal force (damping excluded), as the quasi-static law.
//
// Friction on walls and rods (friction.hpp, "a sphere on a prescribed boundary") has the same
// k_t and mu. Its history is kept here (boundary_friction()), one entry per (boundary, sphere),
// allocated only when friction is on and the scene has walls or rods: explicit, the spring xi
// advanced by the slip of the contact point relative to the boundary moving at its `velocity`,
// capped with the elastic F_n, reset when the contact opens; quasi-static, the committed xi_0
// and the lagged F_n (lag_normal_forces), with anchors from the sphere's and the boundary's
// positions recorded by set_increment_start.
#include <Eigen/Sparse>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "models/contact_normal.hpp"
#include "models/friction.hpp"
#include "models/rod.hpp"
#include "models/wall.hpp"
#include "src/core/state.hpp"
#include "models/model_spec.hpp"

namespace tangle {

using PairList = std::vector<std::pair<int, int>>;

/// Per-contact history, entry k belonging to pair k of the list it was bound to.
class ContactHistory {
 public:
  /// Re-index to a new pair list: pairs already present keep their history, new ones start
  /// from xi = 0, fn = 0.
  void rebind(const PairList& pairs);
  std::size_t size() const { return keys_.size(); }

  std::vector<Vec3> xi;     ///< spring [m]: explicit = current; quasi-static = committed xi_0
  std::vector<double> fn;   ///< normal force [N]: explicit = last evaluation; quasi-static = lagged F_n
  std::vector<Vec3> n;      ///< explicit: contact normal of the last evaluation (frame rotation)

 private:
  std::vector<std::uint64_t> keys_;
};

/// Friction history of the contacts of every sphere with one kind of boundary, sphere-major:
/// entry at(i, b) = i * boundaries + b for sphere i and boundary b (index in walls() or rods()).
struct BoundaryHistory {
  std::size_t boundaries = 0;  ///< boundaries per sphere in this layout
  std::vector<Vec3> xi;    ///< spring [m]: explicit = current; quasi-static = committed xi_0
  std::vector<double> fn;  ///< normal force [N]: explicit = last evaluation; quasi-static = lagged F_n
  std::vector<Vec3> n;     ///< explicit: contact normal of the last evaluation (frame rotation)
  std::size_t at(std::size_t sphere, std::size_t boundary) const { return sphere * boundaries + boundary; }
};

/// Friction history of all sphere-boundary contacts.
struct BoundaryFriction {
  BoundaryHistory walls, rods;
};

/// Statistics of one force evaluation.
struct ForceStats {
  int active_contacts = 0;  ///< sphere-sphere pairs with delta > 0
  double max_overlap = 0;   ///< largest delta over all contacts, walls and rods [m]
};

class Model {
 public:
  /// Checks the system (always on): positive finite radii and rest lengths, finite state and
  /// stiffnesses; throws InputError naming the particle and sphere (or bond).
  Model(const System& system, const ModelSpec& spec);

  const std::vector<std::string>& term_names() const { return terms_; }
  bool has_term(const std::string& name) const;
  bool has_damping() const { return damping_beta_ > 0; }
  const NormalLaw& normal_law() const { return law_; }
  const FrictionLaw& friction_law() const { return friction_; }
  /// Smoothing of the quasi-static friction potential (FrictionLaw::smoothing), in [0, 1).
  void set_friction_smoothing(double smoothing);

  /// Boundaries: move (point/axis, velocity), deactivate or append during a run. Do not
  /// erase or reorder: the boundary friction history is indexed by position.
  std::vector<Wall>& walls() { return walls_; }
  std::vector<Rod>& rods() { return rods_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<Rod>& rods() const { return rods_; }

  /// Committed plastic bending rotation of each bond (i's body frame) [rad].
  const std::vector<Vec3>& plastic_rotations() const { return plastic_; }

  /// Friction history of the sphere-wall and sphere-rod contacts (empty unless friction is on
  /// and there are walls or rods; sized on the next evaluation after a boundary is appended).
  const BoundaryFriction& boundary_friction() const { return boundary_; }
  /// Replace that history, e.g. to roll back a failed quasi-static increment to a snapshot
  /// taken with boundary_friction() (it belongs with the ContactHistory of the same state).
  void set_boundary_friction(const BoundaryFriction& b) { boundary_ = b; }
  /// Largest change [N] of a sphere-boundary lagged F_n made by the last lag_normal_forces()
  /// (0 without boundary friction): a fixed point of the lag has to see this settle as well
  /// as the change of ContactHistory::fn.
  double boundary_lag_change() const { return boundary_lag_change_; }

  // ---- explicit path ----------------------------------------------------------------------
  /// Overwrites f, tau (resized to the sphere count) with the total force [N] and torque
  /// [N m] on every sphere: minus the gradient of all energy terms, the explicit friction law
  /// (history advanced in place by the motion over dt, from s.v and s.omega) and normal
  /// damping. Also commits the plastic hinges. OpenMP over bonds and contacts (serial below
  /// 4096 bonds + pairs + spheres), per-thread buffers reduced in thread order: the result is
  /// bitwise reproducible for a given thread count. Debug builds assert finite input; call
  /// check_state() now and then for an always-on check.
  ForceStats accumulate_forces(const Spheres& s, const PairList& pairs, ContactHistory& history, double dt,
                               std::vector<Vec3>& f, std::vector<Vec3>& tau);

  // ---- quasi-static path --------------------------------------------------------------------
  /// Snapshot of the increment start (anchors of the friction potential): sphere poses and the
  /// current positions of the walls and rods.
  void set_increment_start(const Spheres& s);
  /// history.fn <- current elastic normal force of every pair (the lag of the Huber potential);
  /// likewise the lag of every sphere-boundary contact in boundary_friction() (the only Model
  /// state this writes).
  void lag_normal_forces(const Spheres& s, const PairList& pairs, ContactHistory& history) const;
  /// End of a converged increment: history.xi <- return-mapped spring (0 where fn = 0),
  /// history.fn <- current normal force (boundary contacts likewise), plastic hinges
  /// committed, increment start <- s and the current boundary positions.
  void commit_increment(const Spheres& s, const PairList& pairs, ContactHistory& history);

  /// Total energy [J] (friction: Huber potential of the increment; plastic: incremental).
  double energy(const Spheres& s, const PairList& pairs, const ContactHistory& history) const;
  /// Global gradient, size 6N (dofs.hpp layout) [N, N m].
  Eigen::VectorXd gradient(const Spheres& s, const PairList& pairs, const ContactHistory& history) const;
  /// Global Hessian 6N x 6N, both triangles stored (symmetric), compressed columns [N/m, N,
  /// N m/rad]. Pattern: all 6x6 diagonal blocks, plus both blocks of every bond and of every
  /// contact that is loaded (overlapping, or with a lagged friction force).
  Eigen::SparseMatrix<double> hessian(const Spheres& s, const PairList& pairs,
                                      const ContactHistory& history) const;
  /// Same, into H (its storage is reused: the fast form for repeated Newton iterations).
  /// Not re-entrant: one Hessian assembly per Model at a time. The Hessian of a bond whose
  /// spheres and plastic rotation are bitwise those of the previous call is not recomputed
  /// (the bonds of the System must not change after construction).
  void hessian(const Spheres& s, const PairList& pairs, const ContactHistory& history,
               Eigen::SparseMatrix<double>& H) const;

  /// Always-on check of a state during a run: finite x, q (unit), v, omega; throws
  /// InvariantError naming the particle and sphere (the system given to the constructor is
  /// checked the same way as input: InputError).
  void check_state(const Spheres& s) const;

  /// What the friction potential of pair k (spheres a, b) holds fixed in the increment: the
  /// committed spring and lagged F_n of h, the contact anchor at the increment start.
  FrictionIncrement friction_increment(const Spheres& s, int a, int b, std::size_t k,
                                       const ContactHistory& h) const;

 private:
  /// What makes a state unusable (non-finite or non-unit values), naming the sphere; empty if none.
  std::string state_problem(const Spheres& s) const;
  std::string sphere_name(int i) const;
  bool boundary_friction_on() const { return friction_on_ && (!walls_.empty() || !rods_.empty()); }
  /// Size the boundary history to the current boundary and sphere counts (new entries zero).
  void fit_boundary_history(std::size_t spheres) const;
  /// Calls fn(origin, increment, history, k) for every loaded sphere-boundary friction contact
  /// of sphere i (quasi-static form; origin = the boundary's current reference point).
  template <class Fn>
  void each_boundary_friction(const Spheres& s, std::size_t i, Fn&& fn) const;

  const System* system_;
  std::vector<std::string> terms_;
  bool bonds_ = false, contact_ = false, friction_on_ = false, gravity_on_ = false;
  NormalLaw law_;
  FrictionLaw friction_;
  double damping_beta_ = 0;
  Vec3 gravity_ = Vec3::Zero();
  std::vector<Wall> walls_;
  std::vector<Rod> rods_;
  std::vector<Vec3> plastic_;
  std::vector<Vec3> start_x_;
  std::vector<Quat> start_q_;
  std::vector<Wall> start_walls_;  // boundaries at the increment start
  std::vector<Rod> start_rods_;
  mutable BoundaryFriction boundary_;  // mutable: lag_normal_forces() updates its lag
  mutable double boundary_lag_change_ = 0;
  std::vector<std::vector<Vec3>> buf_f_, buf_t_;  // per-thread accumulation buffers
  /// What a bond Hessian depends on besides the (fixed) bond: its value is reused while
  /// these are bitwise the same (the clamped and resting parts of a system, and the second
  /// assembly at one state of a Newton iteration).
  struct BondInputs {
    Vec3 xi, xj, plastic;
    Eigen::Vector4d qi, qj;
    bool operator==(const BondInputs& o) const {
      return xi == o.xi && xj == o.xj && plastic == o.plastic && qi == o.qi && qj == o.qj;
    }
  };
  mutable std::vector<Mat12> hess_bond_, hess_pair_;  // per-stencil Hessians (reused storage)
  mutable std::vector<BondInputs> hess_bond_inputs_;  // inputs of hess_bond_[k]
  mutable std::vector<Mat6> hess_sphere_;
};

}  // namespace tangle
