#include "models/bond_term.hpp"

#include <algorithm>
#include <limits>

#include "models/bond.hpp"
#include "src/core/errors.hpp"

namespace tangle {
namespace {

struct BondState : TermState {
  std::vector<Vec3> plastic;
  explicit BondState(std::vector<Vec3> p) : plastic(std::move(p)) {}
};

}  // namespace

BondTerm::BondTerm(const System& system) : system_(system), plastic_(system.bonds.size(), Vec3::Zero()) {
  for (std::size_t k = 0; k + kLanes <= system.bonds.size(); k += kLanes) lanes_.push_back(bond_lanes(&system.bonds[k]));
}

void BondTerm::add_stencil_forces(const Spheres& s, double, ForceBuffers& buf) {
  const auto& bonds = system_.bonds;
  const long nb = static_cast<long>(bonds.size());
  auto scatter = [&](const Bond& b, const Vec12& g) {
    TANGLE_DEBUG_ASSERT(g.allFinite());
    buf.f[b.i] -= g.segment<3>(0);
    buf.t[b.i] -= g.segment<3>(3);
    buf.f[b.j] -= g.segment<3>(6);
    buf.t[b.j] -= g.segment<3>(9);
  };
  // kLanes bonds at a time where they can be evaluated together (elastic, small relative
  // rotations), one by one otherwise; the forces are added in bond order either way.
  const long batches = (nb + kLanes - 1) / kLanes;
#pragma omp for schedule(static) nowait
  for (long c = 0; c < batches; ++c) {
    const long first = c * kLanes, end = std::min(nb, first + kLanes);
    Vec12 g[kLanes];
    if (c < static_cast<long>(lanes_.size()) && lanes_[c] &&
        bond_gradients(*lanes_[c], s.x.data(), s.q.data(), &plastic_[first], g)) {
      for (int l = 0; l < kLanes; ++l) scatter(bonds[first + l], g[l]);
      continue;
    }
    for (long k = first; k < end; ++k) {
      const Bond& b = bonds[k];
      scatter(b, bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k], &plastic_[k]));
    }
  }
}

void BondTerm::add_energy(const Spheres& s, const IncrementStart&, double& e) const {
  const auto& bonds = system_.bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    e += bond_energy(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]);
  }
}

void BondTerm::add_gradient(const Spheres& s, const IncrementStart&, Eigen::VectorXd& g) const {
  const auto& bonds = system_.bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    const Vec12 gs = bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]);
    g.segment<6>(kDofsPerSphere * b.i) += gs.head<6>();
    g.segment<6>(kDofsPerSphere * b.j) += gs.tail<6>();
  }
}

void BondTerm::compute_hessian(const Spheres& s, const IncrementStart&, int threads,
                               std::vector<std::pair<int, int>>& couplings) const {
  const auto& bonds = system_.bonds;
  const long nb = static_cast<long>(bonds.size());
  for (const Bond& b : bonds) couplings.emplace_back(b.i, b.j);
  if (hess_inputs_.size() != static_cast<std::size_t>(nb)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();  // matches nothing: computed first time
    hess_inputs_.assign(nb, Inputs{Vec3::Constant(nan), Vec3::Constant(nan), Vec3::Constant(nan),
                                   Eigen::Vector4d::Constant(nan), Eigen::Vector4d::Constant(nan)});
  }
  hess_.resize(nb);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long k = 0; k < nb; ++k) {
    const Bond& b = bonds[k];
    const Inputs in{s.x[b.i], s.x[b.j], plastic_[k], s.q[b.i].coeffs(), s.q[b.j].coeffs()};
    if (in == hess_inputs_[k]) continue;
    hess_inputs_[k] = in;
    hess_[k] = bond_hessian(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]);
  }
}

void BondTerm::scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const {
  const auto& bonds = system_.bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) assembly.add_stencil(own, bonds[k].i, bonds[k].j, hess_[k]);
}

void BondTerm::commit_increment(const Spheres& s, const IncrementStart&) {
  const auto& bonds = system_.bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k)
    plastic_[k] = bond_plastic_rotation(bonds[k], s.q[bonds[k].i], s.q[bonds[k].j], plastic_[k]);
}

std::unique_ptr<TermState> BondTerm::save() const { return std::make_unique<BondState>(plastic_); }

void BondTerm::restore(const TermState& state) { plastic_ = static_cast<const BondState&>(state).plastic; }

void BondTerm::write_state(StateWriter& out) const {
  out.section("bonds");
  out.put(plastic_);
}

void BondTerm::read_state(StateReader& in) {
  in.section("bonds");
  std::vector<Vec3> plastic = in.get_vec3s();
  if (plastic.size() != plastic_.size())
    throw InputError("state file " + in.path() + ": " + std::to_string(plastic.size()) + " bonds, this system has " +
                     std::to_string(plastic_.size()));
  plastic_ = std::move(plastic);
}

}  // namespace tangle
