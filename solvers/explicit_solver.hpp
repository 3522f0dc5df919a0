#pragma once
// Explicit DEM path (docs/design.md §5): velocity Verlet for translations and a quaternion
// update for rotations (spheres: isotropic inertia, so no gyroscopic term), forces and torques
// from Model::accumulate_forces (minus the gradient of the energy, explicit friction law,
// contact damping), optional Cundall local damping, prescribed groups (clamped or moving at a
// velocity reached smoothly), the model's contacts searched again by the skin criterion.
#include <string>
#include <vector>

#include "models/model.hpp"
#include "solvers/solver_keys.hpp"
#include "src/core/state.hpp"
#include "src/scene/values.hpp"

namespace tangle {

/// Settings of the explicit path; defaults and bounds are those of the [solver] keys.
struct ExplicitOptions {
  double time_step = solver_key("time_step").default_number();          ///< dt [s]; 0 = safety * stable estimate
  double safety = solver_key("safety").default_number();                ///< fraction of the stable estimate
  double local_damping = solver_key("local_damping").default_number();  ///< Cundall alpha: F -= alpha |F| sign(v)
  /// The options outside their keys' bounds.
  std::vector<OptionProblem> problems() const;
  /// Throws InputError naming each option outside its key's bounds.
  void validate() const { throw_option_problems(problems()); }
};

/// The explicit options of a scene's [solver] section.
ExplicitOptions explicit_options(const ValueTable& solver);

/// Displacement at time t [s] of a motion of unit velocity reached smoothly over ramp_time
/// (velocity S(t / ramp_time), S(x) = 3x^2 - 2x^3; ramp_time 0: at once) [m per m/s].
double ramp_integral(double t, double ramp_time);

/// A rigid translation without rotation, from time `start` at `velocity` (zero = held in
/// place). With a ramp the velocity grows smoothly from 0 to `velocity` over `ramp_time`
/// (v(t) = velocity S((t - start) / ramp_time), S(x) = 3x^2 - 2x^3), so the start sends no
/// shock wave.
struct Motion {
  Vec3 velocity = Vec3::Zero();  ///< [m/s]
  double ramp_time = 0;          ///< [s]
  double start = 0;              ///< [s]
  /// Displacement from `start` to t [m] (zero before start).
  Vec3 displacement_at(double t) const;
};

/// Spheres whose 6 dofs are prescribed by a motion.
struct PrescribedGroup {
  std::string name;
  std::vector<int> spheres;
  Motion motion;
};

/// Estimate of the largest stable Verlet time step [s]: min over bonds of sqrt(m/k) for the
/// axial, shear and rotational (bending/twist + shear coupling k_s r0^2/4, over I) modes, and
/// over contacts of sqrt(m/k_c) with k_c the normal stiffness at an overlap of
/// `contact_overlap` (a fraction of the smaller diameter). sqrt(m/k) = 2/omega_max of a chain.
double stable_time_step(const System& system, const Model& model, double contact_overlap = 0.05);

/// Multiplies every sphere mass and rotational inertia by `factor` (density scaling).
void scale_masses(Spheres& spheres, double factor);

class ExplicitSolver {
 public:
  /// Throws InputError for bad options or a time step above the stable estimate.
  ExplicitSolver(System& system, Model& model, std::vector<PrescribedGroup> groups, const ExplicitOptions& options);

  /// One velocity-Verlet step of dt.
  void step();

  double time() const { return time_; }
  long steps() const { return steps_; }
  double time_step() const { return dt_; }
  double stable_estimate() const { return dt_stable_; }
  const std::vector<Vec3>& forces() const { return f_; }
  const std::vector<Vec3>& torques() const { return tau_; }
  const ForceStats& last_stats() const { return stats_; }

  /// Force the prescription applies to the group to hold it [N]: -(sum of model forces).
  Vec3 reaction(const std::string& group) const;
  const PrescribedGroup& group(const std::string& name) const;
  /// External force on sphere i [N], added to the model's forces from the next step on.
  void set_external_force(int sphere, const Vec3& force);
  /// Cundall local damping alpha from the next step on (a protocol's stages may differ);
  /// InputError outside the key's bounds, naming solver.local_damping.
  void set_local_damping(double alpha);
  double local_damping() const { return options_.local_damping; }
  /// From now on the group moves at `velocity`, reached over ramp_time [s] from its present
  /// velocity of zero (a group changes motion only from rest, e.g. between the stages of a
  /// protocol).
  void set_group_motion(const std::string& group, const Vec3& velocity, double ramp_time);
  /// From now on the model's boundary `index` moves at `velocity` reached over ramp_time [s]
  /// (zero velocity: it stops), translated with the spheres at every step; its `velocity`
  /// is that of the step (damping and friction see it).
  void set_boundary_motion(std::size_t index, const Vec3& velocity, double ramp_time);

  /// What the next step needs beyond the spheres and the model: time, step count, local
  /// damping, the forces of the current state, the motions of groups and boundaries. Reading continues the run bit
  /// for bit; InputError when the state's time step or groups differ from this solver's.
  void write_state(StateWriter& out) const;
  void read_state(StateReader& in);

  double kinetic_energy() const;  ///< translational + rotational [J]
  /// Potential energy of the conservative terms [J] (meaningful without friction).
  double potential_energy() const;

 private:
  /// Forces and torques at the current state: the model's, then per sphere the external
  /// loads and local damping.
  void compute_forces();
  void compute_model_forces();
  void add_external_and_damping(long i);
  void impose_prescribed();
  void move_boundaries();

  System& system_;
  Model& model_;
  std::vector<PrescribedGroup> groups_;
  std::vector<std::pair<std::size_t, Motion>> boundary_motions_;  // (boundary index, motion)
  std::vector<Vec3> boundary_steps_;  // displacement of each moving boundary over the coming step
  ExplicitOptions options_;
  std::vector<char> prescribed_;
  std::vector<Vec3> f_, tau_, external_;
  // The half kick's factors dt/(2 m) and dt/(2 I) per sphere: the masses and the time step
  // are fixed for the solver's life (the step is derived from the masses).
  std::vector<double> kick_v_, kick_omega_;
  ForceStats stats_;
  double dt_ = 0, dt_stable_ = 0, time_ = 0;
  long steps_ = 0;
};

}  // namespace tangle
