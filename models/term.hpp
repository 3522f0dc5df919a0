#pragma once
// A term of the model (docs/design.md §8.4): one physical term assembled over its stencils,
// for both solution paths, with the history it carries. The Model is a list of terms (made by
// the table in model.cpp) and writes each loop once over the list: the explicit force
// evaluation, the energy, gradient and Hessian, and the increment hooks. The physics of each
// term (energy, gradient, Hessian of one stencil) lives in its own unit (bond.hpp,
// contact_normal.hpp, friction.hpp, boundary.hpp, gravity.hpp); a term only assembles it.
//
// Stencils are of two kinds: two spheres (bonds, sphere-sphere contacts), whose forces go to
// per-thread buffers and whose Hessians are 12x12 blocks coupling the two spheres; and one
// sphere (gravity, contacts with boundaries), whose forces are added per sphere after the
// per-thread sums and whose Hessians are 6x6 diagonal blocks.
#include <Eigen/Sparse>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "models/assembly.hpp"
#include "src/core/state.hpp"
#include "src/io/state_file.hpp"

namespace tangle {

/// Statistics of one force evaluation.
struct ForceStats {
  int active_contacts = 0;  ///< sphere-sphere pairs with delta > 0
  double max_overlap = 0;   ///< largest delta over all contacts, boundaries included [m]
};

/// The poses of the spheres at the start of the quasi-static increment: the anchors of the
/// incremental friction potential (set by Model::begin_increment).
struct IncrementStart {
  std::vector<Vec3> x;
  std::vector<Quat> q;
};

/// A term's part of a force evaluation on one thread: its buffers (forces and torques per
/// sphere, summed over the threads in thread order afterwards), its statistics and its index.
struct ForceBuffers {
  Vec3* f;
  Vec3* t;
  ForceStats& stats;
  int thread;
};

/// What a term saves of its history to roll an attempt back (Model::save / restore).
struct TermState {
  virtual ~TermState() = default;
};

class Term {
 public:
  virtual ~Term() = default;
  /// The physical terms it assembles, as the run log lists them ("contact_normal", "friction").
  virtual std::vector<std::string> names() const = 0;
  /// Its stencils at the last contact search (sizes the parallel work of an evaluation).
  virtual std::size_t stencil_count() const { return 0; }

  // ---- contact search (docs/design.md §5.6) -----------------------------------------------
  /// Whether its contact candidates must be searched again at s (a sphere or a boundary moved
  /// more than half the skin since the last search).
  virtual bool contacts_stale(const Spheres&) const { return false; }
  /// Searches its contact candidates at s; the history of candidates kept is kept.
  virtual void find_contacts(const Spheres&) {}

  // ---- explicit path (docs/design.md §5) ----------------------------------------------------
  /// Before the parallel region: sizes its per-thread scratch for `threads`.
  virtual void begin_forces(int /*threads*/) {}
  /// Forces and torques of its two-sphere stencils into this thread's buffers, its history
  /// advanced over dt: an orphaned `omp for` inside the model's parallel region.
  virtual void add_stencil_forces(const Spheres&, double /*dt*/, ForceBuffers&) {}
  /// Forces and torques of its one-sphere stencils on sphere i, after the per-thread sums
  /// (sphere i is visited by one thread).
  virtual void add_sphere_forces(const Spheres&, std::size_t /*i*/, double /*dt*/, Vec3& /*f*/, Vec3& /*t*/,
                                 ForceBuffers&) {}
  /// After the parallel region: its per-thread results merged in thread order.
  virtual void end_forces() {}

  // ---- quasi-static path (docs/design.md §6) ------------------------------------------------
  /// Adds its energy [J] to e (friction: the incremental potential from `start`).
  virtual void add_energy(const Spheres& s, const IncrementStart& start, double& e) const = 0;
  /// Adds its gradient to g (6 dofs per sphere, models/dofs.hpp) [N, N m].
  virtual void add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const = 0;
  /// Computes its Hessian blocks at s (`threads` OpenMP threads) and appends the sphere pairs
  /// its blocks couple.
  virtual void compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                               std::vector<std::pair<int, int>>& couplings) const = 0;
  /// Adds the blocks of compute_hessian to the block columns `own` of the assembly.
  virtual void scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const = 0;
  /// Adds to the assembled Hessian H (6 dofs per sphere) the difference between its
  /// positive-semidefinite projection and its exact Hessian; none by default.
  virtual void add_projection(const Spheres&, Eigen::SparseMatrix<double>& /*H*/) const {}

  // ---- history of the quasi-static increment ------------------------------------------------
  /// Records what it holds fixed over the increment that starts at s (e.g. boundary poses).
  virtual void begin_increment(const Spheres&) {}
  /// End of a converged increment: commits its history (springs, plastic rotations).
  virtual void commit_increment(const Spheres&, const IncrementStart&) {}
  /// Its lagged normal forces, one per friction contact, in a fixed order [N]: their count,
  /// re-lagging from the state s, reading and writing them.
  virtual std::size_t lag_size() const { return 0; }
  virtual void lag(const Spheres&) {}
  virtual void read_lag(double* /*out*/) const {}
  virtual void write_lag(const double* /*in*/) {}
  /// Largest tangential displacement of a loaded friction contact since `start` [m].
  virtual double largest_slide(const Spheres&, const IncrementStart&) const { return 0; }
  /// Largest contact overlap at s [m].
  virtual double max_overlap(const Spheres&) const { return 0; }

  // ---- rollback and checkpoints -------------------------------------------------------------
  /// Its history and contact candidates (null: it keeps none).
  virtual std::unique_ptr<TermState> save() const { return nullptr; }
  virtual void restore(const TermState&) {}
  /// The same, and what the explicit path's next step needs of it, to a state file and back
  /// (a resumed run continues bit for bit). Reading checks the sizes against the system.
  virtual void write_state(StateWriter&) const {}
  virtual void read_state(StateReader&) {}
};

}  // namespace tangle
