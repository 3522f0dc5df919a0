#pragma once
// The quasi-static path (docs/design.md §6): load increments of the protocol's load parameter
// lambda, each solved as "gradient = 0" over the free dofs by energy minimisation
// (NewtonMinimizer, CHOLMOD) or by KINSOL on the same residual and Jacobian (ModelProblem).
// Driven group g is displaced rigidly by rate_g * lambda (no rotation); a group with rate 0 is a
// clamp. Driven boundaries (rods, walls) are translated the same way; their contacts carry
// friction in the increment like sphere contacts. One increment (quasistatic_increment.cpp) takes named steps: predict (drive the groups,
// start the free spheres on the secant), settle the friction lag (a fixed point, Anderson-
// accelerated, with the contact search), leave saddles (descent along negative curvature),
// accept (the jump and slide tests) and commit. A jump past a limit point is bracketed and
// located to the smallest increment, then relaxed along the overdamped path (relax_snap); the
// increment size adapts to the solves, the slides and the bracket (docs/design.md §6.4-6.6).
#include <array>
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
  /// Iterations of each solve; half as many above the increment floor, where a slow solve is
  /// retried at half the increment instead.
  int max_iterations = static_cast<int>(solver_key("max_iterations").default_number());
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
  int easy_iterations = 8;         ///< a solve within this many iterations (chord steps aside) is easy; >= 1
  /// Above the floor a Newton solve whose residual has not halved over this many iterations
  /// stops, and the increment is retried smaller; >= 1. Next to a limit point, or on a slide
  /// at the Coulomb cap, the minimiser stalls on the projected Hessian with the exact one
  /// indefinite, and a retry converges sooner than iterating on.
  int stall_iterations = 3;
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

/// The options the solver gives its nonlinear solvers for one proximal step (ProximalProblem):
/// the increment's tolerance and iteration limit, the residual test only, no stability check
/// (the increment checks the model's own problem).
NewtonOptions newton_options(const QuasiStaticOptions& o);
KinsolOptions kinsol_options(const QuasiStaticOptions& o);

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

/// Prescribed rigid translation of a boundary of the model (a claw's rod, a moving wall):
/// displacement rate * lambda. Its reaction is the force the prescription applies to hold it,
/// the sum of its contact forces on the spheres (BoundaryTerm::reaction).
struct DrivenBoundary {
  std::string name;
  std::size_t index = 0;     ///< position in the model's BoundaryTerm::boundaries()
  Vec3 rate = Vec3::Zero();  ///< displacement per unit load parameter [-]
};

/// Why an attempt at an increment was refused (and retried at a smaller size): its solve did
/// not converge, its friction lag did not settle, a sphere jumped past a limit point, a contact
/// slid beyond max_slip, the equilibrium was unstable, or the neighbour list kept changing.
enum class Retry { NoConvergence, FrictionLag, Jump, Slide, Unstable, NeighbourList };
inline constexpr std::size_t kRetryCauses = 6;
/// The cause as a column name: no_convergence, friction_lag, jump, slide, unstable, neighbour_list.
const char* retry_name(Retry cause);

/// One accepted increment.
struct IncrementRecord {
  int index = 0;                ///< 1, 2, ...
  double load = 0;              ///< lambda at the end [m]
  double increment = 0;         ///< d lambda [m]
  double energy = 0;            ///< energy at the end (incremental friction potential) [J]
  int iterations = 0;           ///< nonlinear iterations, all solves of the increment
  int chord_steps = 0;          ///< of them, steps on a kept factorisation (SolveResult::chord_steps)
  int linear_solves = 0;
  int shifts = 0;
  int friction_iterations = 0;  ///< solves of the friction-lag fixed point (last pass)
  int solves = 0;               ///< all solves (friction lag x neighbour rebuild passes)
  bool friction_settled = true;  ///< the lag met friction_tolerance (false: accepted at the floor)
  int rebuilds = 0;             ///< contact searches within the increment
  int attempts = 1;             ///< tries (1 + retries at smaller sizes)
  std::array<int, kRetryCauses> retries{};  ///< the refused tries by cause (Retry)
  int retry_iterations = 0;     ///< nonlinear iterations of the refused tries (not in `iterations`)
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

  /// Counts one more solve and its work.
  void add(const SolveResult& r);
  /// Counts the solves and searches of another record (a relaxation that is part of this increment).
  void add(const IncrementRecord& part);
};

/// What a run has done so far (as Ceres' Solver::Summary), read by the log, the summary table
/// and the validation studies.
struct QuasiStaticSummary {
  long increments = 0, iterations = 0, solves = 0;
  long snaps = 0;              ///< limit points relaxed as snaps
  long unsettled = 0;          ///< increments accepted at the floor with an unsettled friction lag
  long unstable = 0;           ///< marginally unstable equilibria accepted
  long kinsol_fallbacks = 0;   ///< KINSOL only: proximal steps the Newton minimiser took where KINSOL stalled
  std::array<long, kRetryCauses> retries{};  ///< refused tries of increments, by cause (Retry)
  long retry_iterations = 0;   ///< their nonlinear iterations (not in `iterations`)
  // cross_check only
  long cross_checked = 0;      ///< increments the other solver was compared on
  long cross_check_misses = 0; ///< increments where it found no equilibrium
  double cross_check_gap = 0;          ///< largest |P_other - P| [N]
  double cross_check_stable_gap = 0;   ///< the same at stable equilibria [N]
  double peak_force = -HUGE_VAL;       ///< largest force conjugate to the load so far [N]
  bool peak_cross_checked = false;     ///< the other solver was compared at that increment
  double cross_check_strength = 0;     ///< its force there [N] (0 when not compared)

  /// Accounts an accepted increment whose force conjugate to the load is `force` [N].
  void add(const IncrementRecord& r, double force);
  /// The columns of a summary table and their values.
  std::vector<std::pair<std::string, double>> columns(bool cross_check) const;
  /// One line for the run log.
  std::string brief_report(bool kinsol, bool cross_check) const;
};

class QuasiStaticSolver {
 public:
  /// Validates the options; fixes the driven spheres in the mask; searches the model's
  /// contacts; the current state is the first equilibrium (the Model's increment start is set
  /// to it).
  QuasiStaticSolver(System& system, Model& model, std::vector<DrivenGroup> groups, const QuasiStaticOptions& options,
                    ProblemScales scales, std::vector<DrivenBoundary> boundaries = {});

  /// Solves one increment (adaptive size, retries). Throws InvariantError at the floor.
  const IncrementRecord& advance();

  /// Starts again from the current state, which the caller replaced (a pile state read from a
  /// file, boundaries moved or removed): contacts searched, the Model's increment start and
  /// lagged forces set there, the load parameter at 0, no secant.
  void restart();
  /// Balances the current state at the current drive (an increment of size 0), however far it
  /// moves: the first solve of a state made elsewhere, e.g. a pile settled on the explicit
  /// path, whose record's max_motion says how far from equilibrium it was. Not counted as an
  /// increment. Throws InvariantError when no equilibrium is found.
  const IncrementRecord& equilibrate();

  double load() const { return load_; }
  double next_increment() const { return du_; }
  /// Largest increment taken, whatever max_increment asks: a driven sphere moves at most the
  /// neighbour skin per increment, so no contact can be stepped over between two contact
  /// searches [m].
  double increment_cap() const { return increment_cap_; }
  const QuasiStaticOptions& options() const { return options_; }
  const ProblemScales& scales() const { return scales_; }
  const IncrementRecord& last() const { return last_; }
  long increments() const { return last_.index; }
  /// The run so far (with cross_check, the KINSOL fallbacks of its dry runs are counted too).
  const QuasiStaticSummary& summary() const { return summary_; }

  /// Reaction on a driven group or boundary at the last equilibrium [N]: the force the
  /// prescription applies (for a group the sum of the gradient over its translations).
  Vec3 reaction(const std::string& name) const;
  /// Force conjugate to the load parameter at the last equilibrium, P = sum_g R_g . rate_g over
  /// the driven groups and boundaries (dW = P d lambda; for the pair test the pair force) [N].
  double load_force() const;
  /// Per sphere: minus the gradient (the net model force) at the last equilibrium [N].
  const std::vector<Vec3>& forces() const { return forces_; }

  /// Per pair of the model's sphere contacts at the last equilibrium.
  std::vector<ContactState> contact_states() const;
  /// Largest contact overlap at the last equilibrium [m].
  double max_overlap() const;
  const DofMask& mask() const { return mask_; }

 private:
  struct Attempt {
    bool ok = false;
    Retry cause = Retry::NoConvergence;  ///< why it was refused (when not ok, or a jump)
    bool jump = false;
    double slide = 0;  ///< > 0: refused for a contact that slid this far [m]
    std::string why;
    double load_force = 0;  ///< dry run: load_force() at the equilibrium reached [N]
  };
  /// What an attempt starts from, to roll it back: the state, the model's history and the
  /// reactions there.
  struct Start {
    std::vector<Vec3> x;
    std::vector<Quat> q;
    ModelState model;
    Eigen::VectorXd gradient;
    std::vector<Vec3> forces;
    double energy = 0;
    std::vector<Vec3> reactions;  ///< of each drive (drive_reactions())
    std::vector<Vec3> boundary_positions;  ///< of each driven boundary
  };
  /// How the friction-lag fixed point of an increment ended.
  struct LagOutcome {
    SolveResult last;  ///< the last solve
    bool jumped = false;
    std::string failure;  ///< why it failed (empty: it converged)
    Retry cause = Retry::NoConvergence;  ///< the kind of failure
  };

  // ---- the steps of one increment (quasistatic_increment.cpp) -------------------------------
  /// `accept_jump`: a jump at the floor is accepted as a snap (else returned as a failure).
  /// `dry_run`: an equilibrium reached is not committed: its load_force() is returned in the
  /// attempt and the state is rolled back to the increment start.
  Attempt try_increment(double du, IncrementRecord& rec, bool accept_jump, bool dry_run = false);
  Start take_start() const;
  void roll_back(const Start& start);
  /// Moves the driven groups and boundaries by du times their rates.
  void drive(double du);
  /// Drives the groups and boundaries by du and starts the free spheres on the last smooth
  /// increment's secant where that moves no sphere beyond a tenth of `bound` and lowers the energy; returns the
  /// predicted state (the secant's, whichever start the minimisation takes).
  Spheres predict(double du, double bound);
  /// Solves at fixed lag until the lagged normal forces settle, searching the contacts again
  /// when a sphere moved beyond half the skin.
  LagOutcome settle_lag(IncrementRecord& rec, bool at_floor);
  /// Leaves an unstable equilibrium along negative curvature and minimises again (up to three
  /// times); `marginal` is set when no lower energy lies along it. False: the descent jumped.
  bool leave_saddles(SolveResult& last, IncrementRecord& rec, bool& marginal);
  /// Records the accepted increment in rec, updates the secant and commits the model.
  void record(double du, const Start& start, const SolveResult& last, double slide, bool snap, IncrementRecord& rec);

  // ---- limit points and step size (quasistatic_solver.cpp) ----------------------------------
  /// Drives the groups and boundaries by du and relaxes the state past the limit point along the overdamped
  /// frictional path, at fixed drive, to an equilibrium; `end_when_stalled`: also ends when a
  /// step is balanced before its commit.
  void relax_snap(double du, IncrementRecord& rec, bool end_when_stalled);
  /// One step (number `step`) of the relaxation from the current state, whose largest net
  /// force is `force`: its length is halved while it fails, and grows after one taken at its
  /// first length (up to `cap`, or far beyond it where friction holds the step).
  void relaxation_step(int step, double force, double cap, double& step_length, IncrementRecord& rec);
  /// An increment du that failed (`why`) at the floor, relaxed as a snap and converged at its
  /// end into `trial`.
  void snap_at_floor(double du, const std::string& why, IncrementRecord& trial);
  /// The size of the next increment after the accepted `rec` of size du.
  void next_increment_after(const IncrementRecord& rec, double du);
  /// One solve at fixed lag: proximal steps (ProximalProblem) from the current state until the
  /// residual of the model's own problem meets the tolerance, k_p divided by 10 after each step
  /// (a far equilibrium is reached in a few steps, not by a slow flow). The stability is not
  /// checked: a friction lag needs it of its last solve only (assess_stability).
  SolveResult solve_once();
  /// Sets r.stability (and its diagnosis) from the model's exact Hessian at the current state.
  void assess_stability(SolveResult& r);
  /// Moves the state from an unstable equilibrium along the eigenvector of the most negative
  /// curvature of the exact Hessian, to a lower energy; false if none is found.
  bool descend_negative_curvature();

  /// Largest displacement of a free sphere from `from` (one position per sphere) [m].
  double free_motion(const std::vector<Vec3>& from) const;
  /// Whether an increment du is at the floor, min_increment (to rounding).
  bool at_increment_floor(double du) const { return du <= min_increment_ * (1 + 1e-9); }
  /// The jump test's bound for an increment du [m]: a free sphere moving more than this from
  /// the increment start has jumped.
  double jump_bound(double du) const;
  /// Work of the drive over an increment du from the reactions `start` to the current ones
  /// (trapezoid) [J].
  double drive_work(const std::vector<Vec3>& start, double du) const;
  /// The reactions of the drives: the groups', then the boundaries' (their rates: drive_rates_).
  std::vector<Vec3> drive_reactions() const;
  /// Stick/slip state of each pair at the current state, in the increment from the Model's start.
  std::vector<ContactState> states_now() const;
  std::string contact_diagnosis(const std::string& dofs) const;
  /// The diagnosis of an increment du [m] that failed at the floor for `why`.
  std::string floor_failure(double du, const std::string& why) const;
  void update_reactions();

  System& system_;
  Model& model_;
  std::vector<DrivenGroup> groups_;
  std::vector<DrivenBoundary> boundaries_;
  std::vector<Vec3> drive_rates_;          // of the groups, then the boundaries
  std::vector<Vec3> boundary_reactions_;   // at the last equilibrium
  QuasiStaticOptions options_;
  QuasiStaticOptions::Nonlinear nonlinear_;  // of the solves now: options_.nonlinear but in a cross-check
  ProblemScales scales_;
  DofMask mask_;
  std::vector<char> prescribed_;
  ModelProblem problem_;
  ProximalProblem proximal_;
  NewtonMinimizer newton_;
  NewtonMinimizer descent_;  // the descent from an unstable equilibrium (checks stability)
  NewtonMinimizer relaxation_;  // the steps of a snap's relaxation (chord steps)
  KinsolSolver kinsol_;
  SparseCholesky stability_cholesky_;
  double load_ = 0, du_ = 0;
  double min_increment_ = 0, max_increment_ = 0;  // floor and ceiling of the increments [m]
  double jump_load_ = HUGE_VAL;  // lambda_j of the last jump not yet passed (bracket of a limit point)
  double max_rate_ = 0;
  double increment_cap_ = HUGE_VAL;
  IncrementRecord last_;
  QuasiStaticSummary summary_;
  long kinsol_fallbacks_ = 0;
  int iteration_limit_ = 1;  // of each solve in the current attempt (try_increment sets it)
  int stall_window_ = 0;     // NewtonMinimizer::solve's, in the current attempt (0: none)
  Eigen::VectorXd gradient_;  // full gradient at the last equilibrium
  std::vector<Vec3> forces_;
  // Secant of the last smooth increment, per unit load: translation and rotation vector of each
  // sphere (empty after a snap or before the first increment).
  std::vector<Vec3> secant_x_, secant_w_;
};

}  // namespace tangle
