#pragma once
// The contact term between spheres and boundaries (docs/design.md §3.3): the normal law and
// friction of any Boundary (boundary.hpp), written once, with normal damping on the explicit
// path. Its candidates are the (sphere, boundary) pairs within the skin at the last search,
// sorted by sphere; each carries its friction history (explicit: the current spring and the
// force of the last evaluation; quasi-static: the committed spring and the lagged F_n), kept
// when the candidates are searched again. Each boundary reports its reaction: the force the
// prescription applies to hold it, the sum of its contact forces on the spheres.
#include <memory>
#include <vector>

#include "models/boundary.hpp"
#include "models/term.hpp"

namespace tangle {

/// The friction history of one sphere-boundary contact candidate.
struct BoundaryContactHistory {
  Vec3 xi = Vec3::Zero();  ///< spring [m]
  double fn = 0;           ///< normal force [N]
  Vec3 n = Vec3::Zero();   ///< explicit: normal of the last evaluation
};

class BoundaryTerm : public Term {
 public:
  BoundaryTerm(const System& system, std::vector<std::unique_ptr<Boundary>> boundaries, const NormalLaw& law,
               const FrictionLaw& friction, double damping_beta, double skin);

  std::vector<std::string> names() const override;
  std::size_t stencil_count() const override { return boundary_.size(); }

  bool contacts_stale(const Spheres& s) const override;
  void find_contacts(const Spheres& s) override;

  void begin_forces(int threads) override;
  void add_sphere_forces(const Spheres& s, std::size_t i, double dt, Vec3& f, Vec3& t, ForceBuffers& b) override;
  void end_forces() override;

  void add_energy(const Spheres& s, const IncrementStart& start, double& e) const override;
  void add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const override;
  void compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                       std::vector<std::pair<int, int>>& couplings) const override;
  void scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const override;

  void begin_increment(const Spheres& s) override;
  void commit_increment(const Spheres& s, const IncrementStart& start) override;
  std::size_t lag_size() const override { return history_.size(); }
  void lag(const Spheres& s) override;
  void read_lag(double* out) const override;
  void write_lag(const double* in) override;
  double largest_slide(const Spheres& s, const IncrementStart& start) const override;
  double max_overlap(const Spheres& s) const override;

  /// The candidates and their history (not the boundaries' poses: whoever moves them moves them back).
  std::unique_ptr<TermState> save() const override;
  void restore(const TermState& state) override;
  /// With the boundaries' positions, velocities and activity, and the last reactions.
  void write_state(StateWriter& out) const override;
  void read_state(StateReader& in) override;

  /// The boundaries: move them (translate, velocity) or deactivate them during a run; do not
  /// reorder them (the history is indexed by position).
  std::vector<std::unique_ptr<Boundary>>& boundaries() { return boundaries_; }
  const std::vector<std::unique_ptr<Boundary>>& boundaries() const { return boundaries_; }
  /// Appends a boundary (its contacts are found at the next search).
  void add(std::unique_ptr<Boundary> boundary);
  /// Candidates: their count, the sphere and boundary of candidate c, and its history.
  std::size_t candidate_count() const { return boundary_.size(); }
  int candidate_sphere(std::size_t c) const;
  std::size_t candidate_boundary(std::size_t c) const { return static_cast<std::size_t>(boundary_[c]); }
  const BoundaryContactHistory& history(std::size_t c) const { return history_[c]; }
  /// The history itself, for tests that prepare a state.
  BoundaryContactHistory& mutable_history(std::size_t c) { return history_[c]; }
  /// Reaction of boundary b at the last explicit force evaluation [N].
  const Vec3& reaction(std::size_t b) const { return reaction_[b]; }
  /// Reaction of boundary b at s on the quasi-static path: minus the gradient of its contacts [N].
  Vec3 reaction(const Spheres& s, const IncrementStart& start, std::size_t b) const;
  /// The history of the candidate (sphere, boundary), or nullptr when it is none.
  const BoundaryContactHistory* contact(int sphere, std::size_t boundary) const;

 private:
  /// Calls fn(c, boundary) for every candidate c of sphere i with an active boundary.
  template <class Fn>
  void each_candidate(std::size_t i, Fn&& fn) const;
  /// The friction potential of candidate c (sphere i) in the increment from `start`, if loaded.
  bool friction_increment(const Spheres& s, const IncrementStart& start, std::size_t i, std::size_t c,
                          FrictionIncrement& out) const;

  const System& system_;
  std::vector<std::unique_ptr<Boundary>> boundaries_;
  std::vector<std::unique_ptr<Boundary>> start_;  // the boundaries at the increment start
  const NormalLaw& law_;
  const FrictionLaw& friction_;
  double damping_beta_;
  double skin_;
  // Candidates, sorted by sphere: those of sphere i are [first_[i], first_[i + 1]).
  std::vector<int> first_, boundary_;
  std::vector<BoundaryContactHistory> history_;
  std::vector<Vec3> x_at_search_, boundary_at_search_;
  std::vector<double> extent_at_search_;
  std::vector<std::vector<Vec3>> reaction_by_thread_;
  std::vector<Vec3> reaction_;
  mutable std::vector<std::pair<int, Mat6>> hess_;  // per sphere with candidates
};

}  // namespace tangle
