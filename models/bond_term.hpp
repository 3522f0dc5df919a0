#pragma once
// The bond term (docs/design.md §3.1): the beam bonds of the system (bond.hpp), with the
// committed plastic rotation of each bond as its history.
#include "models/bond.hpp"
#include "models/term.hpp"

namespace tangle {

class BondTerm : public Term {
 public:
  explicit BondTerm(const System& system);

  std::vector<std::string> names() const override { return {"bond"}; }
  std::size_t stencil_count() const override { return system_.bonds.size(); }

  /// Also commits the plastic hinges (the explicit path's history).
  void add_stencil_forces(const Spheres& s, double dt, ForceBuffers& b) override;

  void add_energy(const Spheres& s, const IncrementStart& start, double& e) const override;
  void add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const override;
  /// A bond whose spheres and plastic rotation are bitwise those of the previous call keeps its
  /// block (the clamped and resting parts of a system, and the second assembly at one state).
  void compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                       std::vector<std::pair<int, int>>& couplings) const override;
  void scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const override;

  void commit_increment(const Spheres& s, const IncrementStart& start) override;
  std::unique_ptr<TermState> save() const override;
  void restore(const TermState& state) override;

  /// Committed plastic bending rotation of each bond (i's body frame) [rad].
  const std::vector<Vec3>& plastic_rotations() const { return plastic_; }
  void write_state(StateWriter& out) const override;
  void read_state(StateReader& in) override;

 private:
  /// What a bond Hessian depends on besides the (fixed) bond.
  struct Inputs {
    Vec3 xi, xj, plastic;
    Eigen::Vector4d qi, qj;
    bool operator==(const Inputs& o) const {
      return xi == o.xi && xj == o.xj && plastic == o.plastic && qi == o.qi && qj == o.qj;
    }
  };
  const System& system_;
  std::vector<Vec3> plastic_;
  /// Bonds kLanes at a time (bonds[kLanes c ...] in lanes_[c]); nullopt where one can yield.
  std::vector<std::optional<BondLanes>> lanes_;
  mutable std::vector<Mat12> hess_;
  mutable std::vector<Inputs> hess_inputs_;  // inputs of hess_[k]
};

}  // namespace tangle
