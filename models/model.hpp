#pragma once
// The mechanical model of a scene (docs/design.md §1, §3, §8.4): the list of terms it uses,
// made by the table of terms.cpp from the system and the ModelSpec, and every evaluation
// written once over that list: for the explicit path the forces and torques (minus the gradient
// of every energy term, the explicit friction law with its history, normal damping); for the
// quasi-static path the energy, gradient and sparse Hessian, with friction in its incremental
// form relative to the increment start, and the increment's hooks (begin, lag, commit).
//
// The model owns the terms' state: the contact candidates (searched again by update_contacts()
// when a sphere or boundary has moved more than half the skin) and the friction and plastic
// history. Global dofs: see dofs.hpp. Forces are world-frame, torques world-frame about the
// sphere centre. The Model keeps a reference to the System (bonds, particles, exclusions),
// which must outlive it; the state (Spheres) is passed to every evaluation.
#include <Eigen/Sparse>
#include <memory>
#include <string>
#include <vector>

#include "models/bond_term.hpp"
#include "models/boundary_term.hpp"
#include "models/contact_normal.hpp"
#include "models/friction.hpp"
#include "models/model_spec.hpp"
#include "models/sphere_contact.hpp"
#include "models/term.hpp"
#include "src/core/state.hpp"

namespace tangle {

/// A saved state of every term's history and contact candidates (Model::save / restore).
class ModelState {
 public:
  ModelState() = default;
  ModelState(ModelState&&) = default;
  ModelState& operator=(ModelState&&) = default;

 private:
  friend class Model;
  std::vector<std::unique_ptr<TermState>> terms_;
  IncrementStart start_;
};

class Model {
 public:
  /// Checks the system (always on): positive finite radii and rest lengths, finite state and
  /// stiffnesses; throws InputError naming the particle and sphere (or bond). Searches the
  /// contacts of the system's state and sets the increment start to it.
  Model(const System& system, const ModelSpec& spec);
  Model(const Model&) = delete;
  Model& operator=(const Model&) = delete;

  /// The physical terms assembled, as the run log lists them.
  std::vector<std::string> term_names() const;
  bool has_contact() const { return contacts_ != nullptr; }  ///< contact between spheres
  bool has_friction() const;                                 ///< any friction contact
  bool has_boundaries() const { return boundary_term_ != nullptr; }
  bool has_bonds() const { return bonds_ != nullptr; }
  bool has_damping() const { return damping_beta_ > 0; }
  const NormalLaw& normal_law() const { return law_; }
  const FrictionLaw& friction_law() const { return friction_; }
  /// Smoothing of the quasi-static friction potential (FrictionLaw::smoothing), in [0, 1).
  void set_friction_smoothing(double smoothing);
  /// Neighbour skin of the contact search [m].
  double skin() const { return skin_; }

  // ---- contact search -----------------------------------------------------------------------
  /// Whether a sphere or boundary moved more than half the skin since the last search.
  bool contacts_stale(const Spheres& s) const;
  /// Searches the contacts at s (their history kept where they persist).
  void find_contacts(const Spheres& s);
  /// find_contacts() when stale; returns whether it searched.
  bool update_contacts(const Spheres& s);

  // ---- the terms' parts ---------------------------------------------------------------------
  /// The sphere-sphere contacts (null without a contact term).
  const SphereContactTerm* sphere_contacts() const { return contacts_; }
  SphereContactTerm* sphere_contacts() { return contacts_; }
  /// The sphere-boundary contacts (null without boundaries).
  const BoundaryTerm* boundary_contacts() const { return boundary_term_; }
  BoundaryTerm* boundary_contacts() { return boundary_term_; }
  /// Appends a boundary (a boundary term is made for it if the model had none); its contacts
  /// are found at the next search.
  void add_boundary(std::unique_ptr<Boundary> boundary);
  /// The candidate pairs of the sphere contact term (empty without one).
  const PairList& pairs() const;
  /// Committed plastic bending rotation of each bond (i's body frame) [rad].
  const std::vector<Vec3>& plastic_rotations() const;

  // ---- explicit path ------------------------------------------------------------------------
  /// Overwrites f, tau (resized to the sphere count) with the total force [N] and torque [N m]
  /// on every sphere, the history advanced over dt from s.v and s.omega. OpenMP over the
  /// stencils (serial below 4096 stencils + spheres), per-thread buffers reduced in thread
  /// order: bitwise reproducible for a given thread count. Debug builds assert finite input;
  /// call check_state() now and then for an always-on check.
  ForceStats accumulate_forces(const Spheres& s, double dt, std::vector<Vec3>& f, std::vector<Vec3>& tau);

  // ---- quasi-static path ----------------------------------------------------------------------
  /// The increment starts at s: anchors of the friction potentials, poses of the boundaries.
  void begin_increment(const Spheres& s);
  const IncrementStart& increment_start() const { return start_; }
  /// Every term's lagged normal force is set to the elastic normal force at s.
  void lag_normal_forces(const Spheres& s);
  /// The lagged normal forces of every friction contact, term after term [N].
  Eigen::VectorXd lagged_normal_forces() const;
  void set_lagged_normal_forces(const Eigen::VectorXd& fn);
  /// End of a converged increment: springs and plastic hinges committed, normal forces
  /// re-lagged from s, the next increment started at s.
  void commit_increment(const Spheres& s);
  /// Largest tangential displacement of a loaded friction contact since the increment start [m].
  double largest_slide(const Spheres& s) const;
  /// Largest contact overlap at s, boundaries included [m].
  double max_overlap(const Spheres& s) const;

  /// Total energy [J] (friction: the incremental potential; plastic: incremental).
  double energy(const Spheres& s) const;
  /// Global gradient, size 6N (dofs.hpp layout) [N, N m].
  Eigen::VectorXd gradient(const Spheres& s) const;
  /// Global Hessian 6N x 6N, both triangles stored (symmetric), compressed columns [N/m, N,
  /// N m/rad]. Pattern: all 6x6 diagonal blocks, plus both blocks of every bond and of every
  /// contact that is loaded (overlapping, or with a lagged friction force).
  Eigen::SparseMatrix<double> hessian(const Spheres& s) const;
  /// Same, into H (its storage is reused: the fast form for repeated Newton iterations). Not
  /// re-entrant: one Hessian assembly per Model at a time.
  void hessian(const Spheres& s, Eigen::SparseMatrix<double>& H) const;
  /// Adds to a Hessian assembled at s the terms' positive-semidefinite projections (the
  /// Hessian for steps, docs/design.md §6).
  void add_projection(const Spheres& s, Eigen::SparseMatrix<double>& H) const;

  /// The terms' history, contact candidates and increment start, to roll an attempt back.
  ModelState save() const;
  void restore(const ModelState& state);
  /// The terms' history and contact candidates to a state file and back, term by term under
  /// their names (a resumed run continues bit for bit; InputError for a state of another model).
  void write_state(StateWriter& out) const;
  void read_state(StateReader& in);

  /// Always-on check of a state during a run: finite x, q (unit), v, omega; throws
  /// InvariantError naming the particle and sphere (the system given to the constructor is
  /// checked the same way as input: InputError).
  void check_state(const Spheres& s) const;
  /// "particle 'A' (#0), sphere 3 (global sphere 3)": sphere i as messages name it.
  std::string sphere_name(int i) const;

 private:
  /// What makes a state unusable (non-finite or non-unit values), naming the sphere; empty if none.
  std::string state_problem(const Spheres& s) const;
  /// The threads an evaluation of this model's size runs on.
  int threads_for(std::size_t spheres) const;

  const System* system_;
  NormalLaw law_;
  FrictionLaw friction_;
  double damping_beta_ = 0;
  double skin_ = 0;
  std::vector<std::unique_ptr<Term>> terms_;
  BondTerm* bonds_ = nullptr;                 // the bond term among terms_, if any
  SphereContactTerm* contacts_ = nullptr;     // the sphere contact term among terms_, if any
  BoundaryTerm* boundary_term_ = nullptr;     // the boundary contact term among terms_, if any
  IncrementStart start_;
  std::vector<std::vector<Vec3>> buf_f_, buf_t_;  // per-thread accumulation buffers
  std::vector<ForceStats> stats_;                 // per-thread statistics
};

}  // namespace tangle
