#pragma once
// The quasi-static path (DESIGN 1): displacement-controlled load increments, each solved as
// "gradient = 0" over the free dofs by energy minimisation (NewtonMinimizer, CHOLMOD) or by
// KINSOL on the same residual and Jacobian (ModelProblem).
//
// Load parameter lambda [m]: driven group g is displaced rigidly by rate_g * lambda (no
// rotation); a group with rate 0 is a clamp. For the pair test rate = -1/2 x for A's clamp and
// +1/2 x for C's, so lambda is the change of the clamp separation u.
//
// One increment d lambda, from the last converged state S0 (the Model's increment start):
//  1. the driven spheres move by rate d lambda (the free ones start where they were, or on the
//     last smooth increment's secant, solver.predictor: the proximal steps below move them only
//     as far as they are pushed); the neighbour list is rebuilt if needed;
//  2. friction-lag fixed point: solve with the lagged normal forces F_n of the history (at
//     first those of the predicted state, the free spheres on the secant whichever start the
//     minimisation takes, so that a contact closing in the increment has its friction from the
//     first solve), re-lag F_n from the solution (Anderson-accelerated over the last 4 lags),
//     re-solve, until mu max |F_n,new - F_n,old| <= friction_tolerance *
//     force_scale, walls and rods included (at most friction_iterations solves; without
//     friction: one);
//  3. if a sphere moved more than skin/2 since the neighbour list was built, rebuild it,
//     rebind the history and go back to 2 (no contact is missed);
//     An equilibrium found unstable (a saddle satisfies the residual test) is left along the
//     eigenvector of most negative curvature (inverse iteration on the shifted exact Hessian)
//     and minimised again by the Newton minimiser (up to 3 times, max_iterations each; with
//     KINSOL, KINSOL then polishes the minimiser's result). When no lower energy lies along
//     that direction, or the descent does not end within max_iterations (a marginal
//     instability: a nearly free body, or a body whose contacts all slide at the Coulomb cap,
//     the lagged potential flat along the slide), the equilibrium it started from is accepted
//     with stability Unstable in the record; a state still unstable after three descents is
//     retried smaller (accepted at the floor);
//  4. jump test: when a free sphere moved more than jump_factor * |rate|max * d lambda (plus
//     the larger of 1e-3 of the length scale and tolerance F / k_p, the motion a residual-level
//     force can give in a proximal step), the increment crossed a limit point and the minimiser
//     descended to another stable equilibrium. Above the floor the increment is retried at
//     half the size (the limit point is located to min_increment); at the floor it is
//     accepted as a snap (relaxed, below; a relaxation that ends within the bound reached the
//     increment's own equilibrium and is no snap), with energy released = W_ext - (E_end - E_start),
//     W_ext = sum_g 1/2 (R_g,start + R_g,end) . rate_g d lambda (trapezoid; ~0 on a smooth
//     path, the energy lost in the jump at a snap; frictional dissipation counts too).
//     Without friction the bound is set on the problem (ModelProblem::set_motion_bound): a
//     solve or a descent from a saddle stops as soon as a sphere leaves it (a jump, found
//     after a few steps instead of a descent to the far equilibrium; and a descent that would
//     not end within max_iterations is a jump, not a marginal state). With friction a Newton
//     path along a slide at the cap can leave the bound and come back to an equilibrium near
//     the start, so its jumps are found at the end only;
//     At the floor, a lag that has not settled is accepted (friction_settled = false in the
//     record; the caller reports it): near a frictional limit the lag can cycle at any size;
//  5. commit (springs return-mapped, F_n re-lagged, increment start <- the solution).
// A snap at the floor is not the equilibrium the minimiser jumps to: from the increment start
// the drive is applied and the state relaxes at fixed drive along the overdamped path, in
// proximal steps with k_p = (largest net force on a sphere centre) / (snap_step L): where the
// forces are small against the stiffness a step is a Newton step, elsewhere it moves the
// fastest sphere by about snap_step L (arc-length steps of steepest descent in the sphere
// centres, the rotations minimised in each); a step that moves a sphere by more than twice its
// length (its minimiser runs off where the negative curvature beats k_p) is retried at half
// the length; with friction, after a step that moved less than a tenth of its length the next
// may grow past snap_step (k_p falls away), so that a contact carrying its Coulomb cap, which
// each commit leaves short of its load, is found balanced instead of creeping. Each step is lagged and committed like an
// increment (the friction of a contact that closes during the snap acts from the next step,
// the springs follow the path), until the net forces meet the tolerance; then an increment of
// size 0 converges that equilibrium with a settled lag. The state reached is the end of an
// overdamped frictional motion, the static path's stand-in for the dynamic snap. The motion
// has ended when a step is balanced at its own anchors (before its commit, which can leave a
// sliding contact up to smoothing/4 of its cap short and drive a creep of ever smaller steps),
// or when three kicks along negative curvature leave the state where it was (marginal).
// Each solve (at fixed lag) is a short proximal iteration (ProximalProblem): minimise
// E + 1/2 k_p |x - x_ref|^2 from x_ref = the current state, re-anchor, k_p / 10, ... until the
// residual of E itself meets the tolerance (at most proximal_iterations steps). Before a body is
// loaded it is held only by contacts at the residual level, its equilibrium is not unique, and
// an unregularised Newton (or KINSOL) step sends it along its floppy modes by up to max_step;
// the first proximal step moves it only as far as the forces push it (a residual-level force
// by at most tolerance F / k_p), so both solvers follow the same, explicit-like path: the body
// is pushed along by what touches it. A loaded system meets the tolerance after one or two steps.
// With KINSOL, a proximal step on which KINSOL stalls (its line search on |F| makes no progress
// where a barely touching body moves along a soft mode into contacts whose force grows as
// delta^3/2), or which it ends above the step's starting energy (a root that is no minimiser
// of the step), is taken by the Newton minimiser from the same start, and KINSOL must converge
// from there (kinsol_fallbacks() counts them; the run reports the number): the two solvers
// then share the path through the floppy phase and KINSOL still confirms every equilibrium.
// Newton steps are capped at max_step length scales (rad): the near-floppy modes of a particle
// that barely touches (forces at the residual level) otherwise give steps far too long for the
// nonlinear energy, and the line search stalls.
// Step size: grows x growth after an easy increment (every solve within easy_iterations,
// at most 3 friction-lag solves, no jump), halves on failure (no convergence, a non-finite
// value, an unstable end state, a friction lag that does not settle), never below
// min_increment nor above max_increment; with friction, an increment in which a loaded contact
// slides more than max_slip length scales is retried at the smaller of half its size and
// 0.9 max_slip / slide of it (above the floor), and every next increment is at most
// 0.9 max_slip / slide of the last one. After a jump at load lambda_j the limit point is
// bracketed: until the snap is accepted (or the load reaches lambda_j), an increment covers at
// most half the distance to lambda_j (bisection; growth would only jump again, and a jump
// costs a whole descent to the next equilibrium). A failure at the floor is relaxed as a snap
// (above); when that fails too, InvariantError is thrown with a diagnosis: the dofs that
// dominate the residual and the most loaded contacts of their spheres (the state is left where
// the relaxation stopped).
#include <cmath>
#include <string>
#include <vector>

#include "models/model.hpp"
#include "solvers/kinsol_solver.hpp"
#include "solvers/newton_minimizer.hpp"
#include "solvers/quasistatic_problem.hpp"
#include "solvers/solver_keys.hpp"
#include "src/core/neighbours.hpp"
#include "src/scene/values.hpp"

namespace tangle {

/// Settings of the quasi-static path. Those that are [solver] keys take the keys' defaults and
/// bounds; increments are in units of load_scale (the protocol's length l; 1 = metres). The
/// rest are internal parameters of the algorithm (docs/design.md §6), checked as options.
struct QuasiStaticOptions {
  enum class Nonlinear { Newton, Kinsol } nonlinear = Nonlinear::Newton;
  double load_scale = 1;  ///< length the increments are given in [m]; > 0
  double increment = solver_key("increment").default_number();          ///< first increment [load_scale]
  double min_increment = solver_key("min_increment").default_number();  ///< floor [load_scale]; <= increment
  double max_increment = solver_key("max_increment").default_number();  ///< ceiling [load_scale]; >= increment
  double tolerance = solver_key("tolerance").default_number();          ///< scaled residual tolerance of each solve
  int max_iterations = static_cast<int>(solver_key("max_iterations").default_number());  ///< iterations of each solve
  /// Solves of the friction-lag fixed point.
  int friction_iterations = static_cast<int>(solver_key("friction_iterations").default_number());
  double friction_tolerance = solver_key("friction_tolerance").default_number();  ///< change of the lagged F_n, over force_scale
  /// FrictionLaw::smoothing set on the model: a C2 band of this half-width (over xi_c) at the
  /// Coulomb cap. At the bare kink (0) a contact at the cap flips stick/slip from one lag to the next.
  double friction_smoothing = solver_key("friction_smoothing").default_number();
  /// Secant predictor: each increment's minimisation starts from the last smooth increment's
  /// secant, scaled to the increment, where that moves no free sphere by more than a tenth of
  /// the jump bound and lowers the incremental energy. Changes the start only.
  bool predictor = solver_key("predictor").default_flag();
  /// Cross-check: before each attempt, the other nonlinear solver (KINSOL for newton, the
  /// Newton minimiser for kinsol) solves the same increment from the same start, with the same
  /// friction lag and snap handling, and the state is rolled back; where both reach an
  /// equilibrium without a jump, the other's force conjugate to the load is recorded
  /// (IncrementRecord::cross_check_force). The path taken is the primary solver's.
  bool cross_check = solver_key("cross_check").default_flag();
  /// Largest tangential displacement of a loaded contact in one increment, in length scales
  /// (above the floor; the next increment is sized to it): the friction potential takes each
  /// contact's path in an increment as a straight segment.
  double max_slip = solver_key("max_slip").default_number();
  // Internal parameters of the algorithm.
  double growth = 1.5;             ///< growth factor after an easy increment; >= 1
  int easy_iterations = 8;         ///< a solve within this many iterations is easy; >= 1
  double max_step = 0.05;          ///< Newton step cap, in length scales (rad); > 0
  double jump_factor = 20;         ///< jump test (see above); > 1
  double kinsol_regularization = 1e-8;  ///< KinsolOptions::jacobian_regularization; >= 0
  double proximal_stiffness = 1e-4;  ///< k_p of the proximal term, over force/length scale; >= 0 (0: none)
  int proximal_iterations = 8;       ///< proximal steps of one lag solve (k_p / 10 each); >= 1
  double snap_step = 0.05;           ///< relaxation step of a snap, in length scales; > 0
  int snap_steps = 3000;             ///< relaxation steps of a snap; >= 1
  /// The options outside their bounds: scene keys by their key, internal parameters by name.
  std::vector<OptionProblem> problems() const;
  /// Throws InputError naming each option outside its bounds.
  void validate() const { throw_option_problems(problems()); }
};

/// The quasi-static options of a scene's [solver] section, increments in units of load_scale [m].
QuasiStaticOptions quasistatic_options(const ValueTable& solver, double load_scale);

/// The minimisation of one proximal step: E(u) + 1/2 k_p sum_i |x_i - x_i,ref|^2 [J] over the
/// free dofs of `inner`, x_i the free sphere centres, x_ref their positions at the last
/// set_anchor() (rotations carry no term). One implicit-Euler step of the overdamped motion
/// c dx/dt = -dE/dx with c / dt = k_p: a body held by nothing (forces at the residual level)
/// moves only as far as the forces push it, and every step has a unique minimiser.
class ProximalProblem : public MinimizationProblem {
 public:
  ProximalProblem(MinimizationProblem& inner, double stiffness);
  /// x_ref <- the current state.
  void set_anchor() { offset_.setZero(); }
  /// k_p [N/m], >= 0.
  void set_stiffness(double k);

  Index size() const override { return inner_.size(); }
  double energy() override;
  void gradient(Vector& g) override;
  void hessian(SparseMatrix& H) override;
  void exact_hessian(SparseMatrix& H) override;
  void apply_step(const Vector& du) override;
  void save() override;
  void restore() override;
  double force_scale() const override { return inner_.force_scale(); }
  double length_scale() const override { return inner_.length_scale(); }
  std::vector<Index> rotation_blocks() const override { return inner_.rotation_blocks(); }
  std::string describe_dof(Index i) const override { return inner_.describe_dof(i); }
  bool left_region() const override { return inner_.left_region(); }

 private:
  void add_diagonal(SparseMatrix& H) const;
  MinimizationProblem& inner_;
  double k_;                  // k_p [N/m]
  Vector translation_;        // 1 on translation dofs, 0 on rotations
  Vector offset_, saved_;     // x - x_ref on the translation dofs (0 on rotations) [m]
};

/// Prescribed rigid motion of a group of spheres: displacement rate * lambda.
struct DrivenGroup {
  std::string name;
  std::vector<int> spheres;
  Vec3 rate = Vec3::Zero();  ///< displacement per unit load parameter [-]
};

/// One accepted increment.
struct IncrementRecord {
  int index = 0;                ///< 1, 2, ...
  double load = 0;              ///< lambda at the end [m]
  double increment = 0;         ///< d lambda [m]
  double energy = 0;            ///< energy at the end (incremental friction potential) [J]
  int iterations = 0;           ///< nonlinear iterations, all solves of the increment
  int linear_solves = 0;
  int shifts = 0;
  int friction_iterations = 0;  ///< solves of the friction-lag fixed point (last pass)
  int solves = 0;               ///< all solves (friction lag x neighbour rebuild passes)
  bool friction_settled = true;  ///< the lag met friction_tolerance (false: accepted at the floor)
  int rebuilds = 0;             ///< neighbour-list rebuilds within the increment
  int attempts = 1;             ///< tries (1 + retries at smaller sizes)
  double residual = 0;          ///< scaled residual at the end
  Stability stability = Stability::NotChecked;
  int stick = 0, slip = 0;      ///< loaded contacts sticking / slipping
  bool snap = false;
  double energy_released = 0;   ///< W_ext - (E_end - E_start) [J]
  double max_motion = 0;        ///< largest displacement of a free sphere in the increment [m]
  double max_slide = 0;         ///< largest tangential displacement of a loaded contact [m]
  double wall_seconds = 0;      ///< of all attempts
  /// cross_check only: whether the other solver was compared on this increment (both reached
  /// the increment's equilibrium without a jump; not on a snap), and where it was not, whether it
  /// missed (it found no equilibrium, or jumped, where the primary solver converged).
  bool cross_checked = false;
  bool cross_check_missed = false;
  /// The other solver's load_force() at its equilibrium [N] (compare with the primary's).
  double cross_check_force = 0;
};

class QuasiStaticSolver {
 public:
  /// Validates the options; fixes the driven spheres in the mask; builds the neighbour list;
  /// the current state is the first equilibrium (the Model's increment start is set to it).
  QuasiStaticSolver(System& system, Model& model, std::vector<DrivenGroup> groups, const QuasiStaticOptions& options,
                    ProblemScales scales);

  /// Solves one increment (adaptive size, retries). Throws InvariantError at the floor.
  const IncrementRecord& advance();

  double load() const { return load_; }
  double next_increment() const { return du_; }
  /// Largest increment taken, whatever max_increment asks: a driven sphere moves at most the
  /// neighbour skin per increment, so no contact can be stepped over between two neighbour
  /// checks (without it, increments of 0.1 l pass legs through each other) [load units].
  double increment_cap() const { return increment_cap_; }
  const QuasiStaticOptions& options() const { return options_; }
  const ProblemScales& scales() const { return scales_; }
  const IncrementRecord& last() const { return last_; }
  long increments() const { return last_.index; }
  long total_iterations() const { return total_iterations_; }
  /// KINSOL only: proximal steps on which KINSOL stalled and the Newton minimiser took the step
  /// (KINSOL then converged from its result), over the whole run (with cross_check, those of
  /// the cross-check's KINSOL solves too).
  long kinsol_fallbacks() const { return kinsol_fallbacks_; }

  /// Reaction on a group at the last equilibrium [N]: the force the prescription applies,
  /// sum of the gradient over the group's translations.
  Vec3 reaction(const std::string& group) const;
  /// Force conjugate to the load parameter at the last equilibrium, P = sum_g R_g . rate_g
  /// (dW = P d lambda; for the pair test the pair force) [N].
  double load_force() const;
  /// Per sphere: minus the gradient (the net model force) at the last equilibrium [N].
  const std::vector<Vec3>& forces() const { return forces_; }

  /// Per pair of neighbours().pairs() at the last equilibrium.
  std::vector<ContactState> contact_states() const;
  /// Largest sphere-sphere overlap at the last equilibrium [m].
  double max_overlap() const;
  const DofMask& mask() const { return mask_; }

 private:
  struct Attempt {
    bool ok = false;
    bool jump = false;
    double slide = 0;  ///< > 0: refused for a contact that slid this far [m]
    std::string why;
    double load_force = 0;  ///< dry run: load_force() at the equilibrium reached [N]
  };
  /// Largest displacement of a free sphere from `from` (one position per sphere) [m].
  double free_motion(const std::vector<Vec3>& from) const;
  /// Whether an increment du is at the floor, min_increment (to rounding).
  bool at_increment_floor(double du) const { return du <= min_increment_ * (1 + 1e-9); }
  /// The jump test's bound for an increment du [m]: a free sphere moving more than this from
  /// the increment start has jumped (step 4 above).
  double jump_bound(double du) const;
  /// `accept_jump`: a jump at the floor is accepted as a snap (else returned as a failure).
  /// `dry_run`: an equilibrium reached is not committed: its load_force() is returned in the
  /// attempt and the state is rolled back to the increment start.
  Attempt try_increment(double du, IncrementRecord& rec, bool accept_jump, bool dry_run = false);
  /// Drives the groups by du and relaxes the state past the limit point along the overdamped
  /// frictional path, at fixed drive, to an equilibrium (see above); `end_when_stalled`: also
  /// ends when a step is balanced before its commit.
  void relax_snap(double du, IncrementRecord& rec, bool end_when_stalled);
  /// One solve at fixed lag: proximal steps (ProximalProblem) from the current state until the
  /// residual of the model's own problem meets the tolerance, k_p divided by 10 after each step
  /// (a far equilibrium is reached in a few steps, not by a slow flow); the stability is that
  /// of the model.
  SolveResult solve_once();
  /// Moves the state from an unstable equilibrium along the eigenvector of the most negative
  /// curvature of the exact Hessian, to a lower energy; false if none is found.
  bool descend_negative_curvature();
  /// Stick/slip state of each pair at the current state, in the increment from the Model's start.
  std::vector<ContactState> states_now() const;
  std::string contact_diagnosis(const std::string& dofs) const;
  /// The diagnosis of an increment du [m] that failed at the floor for `why`.
  std::string floor_failure(double du, const std::string& why) const;
  void update_reactions();

  System& system_;
  Model& model_;
  std::vector<DrivenGroup> groups_;
  QuasiStaticOptions options_;
  QuasiStaticOptions::Nonlinear nonlinear_;  // of the solves now: options_.nonlinear but in a cross-check
  ProblemScales scales_;
  DofMask mask_;
  std::vector<char> prescribed_;
  ModelProblem problem_;
  ProximalProblem proximal_;
  NewtonMinimizer newton_;
  NewtonMinimizer descent_;  // the descent from an unstable equilibrium (checks stability)
  KinsolSolver kinsol_;
  SparseCholesky stability_cholesky_;
  double load_ = 0, du_ = 0;
  double min_increment_ = 0, max_increment_ = 0;  // floor and ceiling of the increments [m]
  double jump_load_ = HUGE_VAL;  // lambda_j of the last jump not yet passed (bracket of a limit point)
  double max_rate_ = 0;
  double increment_cap_ = HUGE_VAL;
  IncrementRecord last_;
  long total_iterations_ = 0;
  long kinsol_fallbacks_ = 0;
  Eigen::VectorXd gradient_;  // full gradient at the last equilibrium
  std::vector<Vec3> forces_;
  std::string last_failure_;
  // Secant of the last smooth increment, per unit load: translation and rotation vector of each
  // sphere (empty after a snap or before the first increment).
  std::vector<Vec3> secant_x_, secant_w_;
};

}  // namespace tangle
