#pragma once
// The contact term between spheres (docs/design.md §3.2): the normal law (contact_normal.hpp),
// friction (friction.hpp) and, on the explicit path, normal damping (damping.hpp), over the
// candidate pairs of a Verlet list with a skin (src/core/neighbours.hpp). Its history is the
// friction spring and the normal force of each pair, kept parallel to the pair list and carried
// over when the list is searched again: on the explicit path the current spring and the force of
// the last evaluation; on the quasi-static path the committed spring xi_0 and the lagged F_n.
// The explicit friction cap uses the elastic normal force (damping excluded), as the
// quasi-static law does.
#include <cstdint>
#include <vector>

#include "models/contact_normal.hpp"
#include "models/friction.hpp"
#include "models/term.hpp"
#include "src/core/neighbours.hpp"

namespace tangle {

using PairList = std::vector<std::pair<int, int>>;

/// Per-contact history, entry k belonging to pair k of the list it was bound to.
class ContactHistory {
 public:
  /// Re-index to a new pair list: pairs already present keep their history, new ones start
  /// from xi = 0, fn = 0.
  void rebind(const PairList& pairs);
  /// Takes a saved history of the pair list `pairs` as it was.
  void restore(const PairList& pairs, std::vector<Vec3> xi, std::vector<double> fn, std::vector<Vec3> n);
  std::size_t size() const { return keys_.size(); }

  std::vector<Vec3> xi;    ///< spring [m]: explicit = current; quasi-static = committed xi_0
  std::vector<double> fn;  ///< normal force [N]: explicit = last evaluation; quasi-static = lagged F_n
  std::vector<Vec3> n;     ///< explicit: contact normal of the last evaluation (frame rotation)

 private:
  std::vector<std::uint64_t> keys_;
};

/// Stick/slip state of a contact.
enum class ContactState : char { Open = 0, Stick = 1, Slip = 2 };

class SphereContactTerm : public Term {
 public:
  /// `law` and `friction` are the model's (kept by reference: the smoothing may change);
  /// friction.mu = 0: frictionless; damping_beta > 0: normal damping on the explicit path.
  SphereContactTerm(const System& system, const NormalLaw& law, const FrictionLaw& friction, double damping_beta,
                    double skin, bool self_contact);

  std::vector<std::string> names() const override;
  std::size_t stencil_count() const override { return neighbours_.pairs().size(); }

  bool contacts_stale(const Spheres& s) const override { return neighbours_.needs_rebuild(s); }
  void find_contacts(const Spheres& s) override;

  void add_stencil_forces(const Spheres& s, double dt, ForceBuffers& b) override;

  void add_energy(const Spheres& s, const IncrementStart& start, double& e) const override;
  void add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const override;
  void compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                       std::vector<std::pair<int, int>>& couplings) const override;
  void scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const override;
  /// The geometric part -(F_n / r)(I - n n^T) of every compressed contact's normal block (negative
  /// semidefinite: a compressed spring buckles sideways) is removed, which leaves F_n' n n^T.
  void add_projection(const Spheres& s, Eigen::SparseMatrix<double>& H) const override;

  void commit_increment(const Spheres& s, const IncrementStart& start) override;
  std::size_t lag_size() const override { return history_.size(); }
  void lag(const Spheres& s) override;
  void read_lag(double* out) const override;
  void write_lag(const double* in) override;
  double largest_slide(const Spheres& s, const IncrementStart& start) const override;
  double max_overlap(const Spheres& s) const override;

  std::unique_ptr<TermState> save() const override;
  void restore(const TermState& state) override;
  void write_state(StateWriter& out) const override;
  void read_state(StateReader& in) override;

  const PairList& pairs() const { return neighbours_.pairs(); }
  /// The elastic normal force of each candidate pair at s [N], parallel to pairs(), 0 for a pair
  /// apart: what a contact presses with in a state of either path (damping left out), for analysis.
  std::vector<double> normal_forces(const Spheres& s) const;
  const NeighbourList& neighbours() const { return neighbours_; }
  const ContactHistory& history() const { return history_; }
  /// The history itself, for tests that prepare a state.
  ContactHistory& mutable_history() { return history_; }
  bool friction() const { return friction_.mu > 0; }
  /// What the friction potential of pair k (spheres a, b) holds fixed in the increment: the
  /// committed spring and lagged F_n, the contact anchor at the increment start.
  FrictionIncrement friction_increment(const Spheres& s, const IncrementStart& start, std::size_t k) const;
  /// Stick/slip state of each pair at s in the increment from `start`.
  std::vector<ContactState> states(const Spheres& s, const IncrementStart& start) const;
  /// Stick/slip state of each pair at the last committed equilibrium, from the committed springs.
  std::vector<ContactState> committed_states() const;

 private:
  const System& system_;
  const NormalLaw& law_;
  const FrictionLaw& friction_;
  double damping_beta_;
  NeighbourList neighbours_;
  ContactHistory history_;
  // Hessian blocks of the last compute_hessian: 2 = full 12x12 (friction loaded), 1 = the
  // translation block of the normal contact only, 0 = none.
  mutable std::vector<char> kind_;
  mutable std::vector<Mat12> hess_;
};

}  // namespace tangle
