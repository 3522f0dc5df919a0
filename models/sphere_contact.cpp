#include "models/sphere_contact.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "models/damping.hpp"
#include "src/core/errors.hpp"

namespace tangle {

void ContactHistory::rebind(const PairList& pairs) {
  std::unordered_map<std::uint64_t, std::size_t> old;
  old.reserve(keys_.size());
  for (std::size_t k = 0; k < keys_.size(); ++k) old.emplace(keys_[k], k);
  std::vector<std::uint64_t> keys(pairs.size());
  std::vector<Vec3> new_xi(pairs.size(), Vec3::Zero()), new_n(pairs.size(), Vec3::Zero());
  std::vector<double> new_fn(pairs.size(), 0.0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    keys[k] = ContactExclusions::key(pairs[k].first, pairs[k].second);
    const auto it = old.find(keys[k]);
    if (it == old.end()) continue;
    new_xi[k] = xi[it->second];
    new_fn[k] = fn[it->second];
    new_n[k] = n[it->second];
  }
  keys_ = std::move(keys);
  xi = std::move(new_xi);
  fn = std::move(new_fn);
  n = std::move(new_n);
}

void ContactHistory::restore(const PairList& pairs, std::vector<Vec3> xi_saved, std::vector<double> fn_saved,
                             std::vector<Vec3> n_saved) {
  TANGLE_CHECK(xi_saved.size() == pairs.size() && fn_saved.size() == pairs.size() && n_saved.size() == pairs.size(),
               "a saved contact history must have one entry per pair");
  keys_.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) keys_[k] = ContactExclusions::key(pairs[k].first, pairs[k].second);
  xi = std::move(xi_saved);
  fn = std::move(fn_saved);
  n = std::move(n_saved);
}

namespace {

struct SphereContactState : TermState {
  NeighbourList neighbours;
  ContactHistory history;
  SphereContactState(const NeighbourList& n, const ContactHistory& h) : neighbours(n), history(h) {}
};

}  // namespace

SphereContactTerm::SphereContactTerm(const System& system, const NormalLaw& law, const FrictionLaw& friction,
                                     double damping_beta, double skin, bool self_contact)
    : system_(system), law_(law), friction_(friction), damping_beta_(damping_beta), neighbours_(skin, self_contact) {}

std::vector<std::string> SphereContactTerm::names() const {
  if (friction()) return {"contact_normal", "friction"};
  return {"contact_normal"};
}

void SphereContactTerm::find_contacts(const Spheres& s) {
  neighbours_.build(system_, s);
  history_.rebind(neighbours_.pairs());
}

void SphereContactTerm::add_stencil_forces(const Spheres& s, double dt, ForceBuffers& buf) {
  const PairList& pairs = neighbours_.pairs();
  ContactHistory& h = history_;
  const long np = static_cast<long>(pairs.size());
  const bool friction_on = friction();
#pragma omp for schedule(static) nowait
  for (long k = 0; k < np; ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    TANGLE_DEBUG_ASSERT(system_.may_contact(a, b));
    const double ra = s.radius[a], rb = s.radius[b], reach = ra + rb;
    const Vec3 d = s.x[b] - s.x[a];
    const double r2 = d.squaredNorm();
    if (r2 >= reach * reach) {
      h.xi[k].setZero();
      h.fn[k] = 0;
      h.n[k].setZero();
      continue;
    }
    TANGLE_DEBUG_ASSERT(r2 > 0);
    const double r = std::sqrt(r2);
    const Vec3 nrm = d / r;
    const double delta = reach - r, d_eff = effective_diameter(ra, rb);
    const double fn = law_.force(delta, d_eff);
    Vec3 fb = fn * nrm;  // on b
    const Vec3 vrel = s.v[b] - s.v[a];
    if (damping_beta_ > 0) {
      const double m_sum = s.mass[a] + s.mass[b];
      const double m_eff = m_sum > 0 ? s.mass[a] * s.mass[b] / m_sum : 0.0;
      fb += normal_damping_force(normal_damping_coefficient(law_, damping_beta_, delta, d_eff, m_eff), nrm, vrel);
    }
    if (friction_on) {
      const double la = ra - 0.5 * delta, lb = rb - 0.5 * delta;  // contact-point arms
      const Vec3 vc = vrel + s.omega[b].cross(-lb * nrm) - s.omega[a].cross(la * nrm);
      const Vec3 du = (vc - nrm * nrm.dot(vc)) * dt;
      const Vec3& n_old = h.n[k].squaredNorm() > 0 ? h.n[k] : nrm;
      h.xi[k] = friction_update(friction_, h.xi[k], n_old, nrm, du, fn);
      const Vec3 fa_t = friction_.k_t * h.xi[k];  // spring force on a; -fa_t on b
      fb -= fa_t;
      buf.t[a] += la * nrm.cross(fa_t);
      buf.t[b] += lb * nrm.cross(fa_t);
    }
    h.fn[k] = fn;
    h.n[k] = nrm;
    buf.f[b] += fb;
    buf.f[a] -= fb;
    ++buf.stats.active_contacts;
    buf.stats.max_overlap = std::max(buf.stats.max_overlap, delta);
  }
}

FrictionIncrement SphereContactTerm::friction_increment(const Spheres& s, const IncrementStart& start,
                                                        std::size_t k) const {
  const int a = neighbours_.pairs()[k].first, b = neighbours_.pairs()[k].second;
  FrictionIncrement fi;
  fi.law = friction_;
  fi.xi0 = history_.xi[k];
  fi.Fn = history_.fn[k];
  fi.anchor = friction_anchor(start.x[a], start.q[a], s.radius[a], start.x[b], start.q[b], s.radius[b]);
  return fi;
}

void SphereContactTerm::add_energy(const Spheres& s, const IncrementStart& start, double& e) const {
  const PairList& pairs = neighbours_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    e += contact_normal_energy(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
    if (friction() && history_.fn[k] > 0)
      e += friction_qs_energy(friction_increment(s, start, k), s.x[a], s.q[a], s.x[b], s.q[b]);
  }
}

void SphereContactTerm::add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const {
  auto scatter = [&g](int a, int b, const Vec12& gs) {
    g.segment<6>(kDofsPerSphere * a) += gs.head<6>();
    g.segment<6>(kDofsPerSphere * b) += gs.tail<6>();
  };
  const PairList& pairs = neighbours_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    scatter(a, b, contact_normal_gradient(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]));
    if (friction() && history_.fn[k] > 0)
      scatter(a, b, friction_qs_gradient(friction_increment(s, start, k), s.x[a], s.q[a], s.x[b], s.q[b]));
  }
}

void SphereContactTerm::compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                                        std::vector<std::pair<int, int>>& couplings) const {
  const PairList& pairs = neighbours_.pairs();
  const long np = static_cast<long>(pairs.size());
  kind_.assign(np, 0);
  for (long k = 0; k < np; ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    if (friction() && history_.fn[k] > 0)
      kind_[k] = 2;
    else if (sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]) > 0)
      kind_[k] = 1;
    if (kind_[k]) couplings.emplace_back(a, b);
  }
  hess_.resize(np);
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long k = 0; k < np; ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    if (kind_[k] == 2) {
      hess_[k] = friction_qs_hessian(friction_increment(s, start, k), s.x[a], s.q[a], s.x[b], s.q[b]) +
                 contact_normal_hessian(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
    } else if (kind_[k] == 1) {
      hess_[k].topLeftCorner<3, 3>() = contact_normal_block(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
    }
  }
}

void SphereContactTerm::scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const {
  const PairList& pairs = neighbours_.pairs();
  for (std::size_t k = 0; k < kind_.size(); ++k) {
    if (kind_[k] == 2) assembly.add_stencil(own, pairs[k].first, pairs[k].second, hess_[k]);
    if (kind_[k] == 1)
      assembly.add_translation_pair(own, pairs[k].first, pairs[k].second, hess_[k].topLeftCorner<3, 3>());
  }
}

void SphereContactTerm::add_projection(const Spheres& s, Eigen::SparseMatrix<double>& H) const {
  // In place: the assembled pattern holds all four blocks of every overlapping contact.
  for (const auto& [a, b] : neighbours_.pairs()) {
    const double delta = sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]);
    if (!(delta > 0)) continue;
    const Vec3 d = s.x[b] - s.x[a];
    const double r = d.norm();
    const Vec3 n = d / r;
    const double fn = law_.force(delta, effective_diameter(s.radius[a], s.radius[b]));
    const Mat3 C = (fn / r) * (Mat3::Identity() - n * n.transpose());
    for (int q = 0; q < 3; ++q)
      for (int p = 0; p < 3; ++p) {
        const double c = C(p, q);
        H.coeffRef(kDofsPerSphere * a + p, kDofsPerSphere * a + q) += c;
        H.coeffRef(kDofsPerSphere * b + p, kDofsPerSphere * b + q) += c;
        H.coeffRef(kDofsPerSphere * a + p, kDofsPerSphere * b + q) -= c;
        H.coeffRef(kDofsPerSphere * b + p, kDofsPerSphere * a + q) -= c;
      }
  }
}

void SphereContactTerm::commit_increment(const Spheres& s, const IncrementStart& start) {
  if (!friction()) return;
  const PairList& pairs = neighbours_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    history_.xi[k] = history_.fn[k] > 0
                         ? friction_qs_committed(friction_increment(s, start, k), s.x[a], s.q[a], s.x[b], s.q[b])
                         : Vec3::Zero();
  }
}

void SphereContactTerm::lag(const Spheres& s) {
  const PairList& pairs = neighbours_.pairs();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    history_.fn[k] = law_.force(sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]),
                                effective_diameter(s.radius[a], s.radius[b]));
  }
}

void SphereContactTerm::read_lag(double* out) const { std::copy(history_.fn.begin(), history_.fn.end(), out); }

void SphereContactTerm::write_lag(const double* in) { std::copy(in, in + history_.fn.size(), history_.fn.begin()); }

double SphereContactTerm::largest_slide(const Spheres& s, const IncrementStart& start) const {
  if (!friction()) return 0;
  const PairList& pairs = neighbours_.pairs();
  double slide = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!(history_.fn[k] > 0)) continue;
    const int a = pairs[k].first, b = pairs[k].second;
    const FrictionIncrement f = friction_increment(s, start, k);
    slide = std::max(slide, (friction_qs_spring(f, s.x[a], s.q[a], s.x[b], s.q[b]) - f.xi0).norm());
  }
  return slide;
}

std::vector<double> SphereContactTerm::normal_forces(const Spheres& s) const {
  const PairList& pairs = neighbours_.pairs();
  std::vector<double> force(pairs.size(), 0.0);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [a, b] = pairs[k];
    const double delta = sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]);
    if (delta > 0) force[k] = law_.force(delta, effective_diameter(s.radius[a], s.radius[b]));
  }
  return force;
}

double SphereContactTerm::max_overlap(const Spheres& s) const {
  double m = 0;
  for (const auto& [a, b] : neighbours_.pairs()) m = std::max(m, sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]));
  return m;
}

std::vector<ContactState> SphereContactTerm::states(const Spheres& s, const IncrementStart& start) const {
  const PairList& pairs = neighbours_.pairs();
  std::vector<ContactState> st(pairs.size(), ContactState::Open);
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (!(history_.fn[k] > 0)) continue;
    st[k] = ContactState::Stick;
    if (!friction()) continue;
    const int a = pairs[k].first, b = pairs[k].second;
    if (friction_qs_slipping(friction_increment(s, start, k), s.x[a], s.q[a], s.x[b], s.q[b]))
      st[k] = ContactState::Slip;
  }
  return st;
}

std::vector<ContactState> SphereContactTerm::committed_states() const {
  std::vector<ContactState> st(history_.size(), ContactState::Open);
  for (std::size_t k = 0; k < st.size(); ++k) {
    if (!(history_.fn[k] > 0)) continue;
    const bool at_cap = friction() && friction_.k_t * history_.xi[k].norm() >= friction_.mu * history_.fn[k] * (1 - 1e-9);
    st[k] = at_cap ? ContactState::Slip : ContactState::Stick;
  }
  return st;
}

std::unique_ptr<TermState> SphereContactTerm::save() const {
  return std::make_unique<SphereContactState>(neighbours_, history_);
}

void SphereContactTerm::restore(const TermState& state) {
  const auto& saved = static_cast<const SphereContactState&>(state);
  neighbours_ = saved.neighbours;
  history_ = saved.history;
}

void SphereContactTerm::write_state(StateWriter& out) const {
  out.section("sphere contacts");
  out.put(neighbours_.pairs());
  out.put(neighbours_.positions_at_build());
  out.put(static_cast<std::int64_t>(neighbours_.builds()));
  out.put(history_.xi);
  out.put(history_.fn);
  out.put(history_.n);
}

void SphereContactTerm::read_state(StateReader& in) {
  in.section("sphere contacts");
  PairList pairs = in.get_pairs();
  std::vector<Vec3> at_build = in.get_vec3s();
  const long builds = static_cast<long>(in.get_int());
  std::vector<Vec3> xi = in.get_vec3s();
  std::vector<double> fn = in.get_doubles();
  std::vector<Vec3> n = in.get_vec3s();
  const int spheres = static_cast<int>(system_.spheres.size());
  for (const auto& [i, j] : pairs)
    if (!(0 <= i && i < j && j < spheres))
      throw InputError("state file " + in.path() + ": a contact pair names a sphere this system does not have");
  if (at_build.size() != system_.spheres.size() || xi.size() != pairs.size() || fn.size() != pairs.size() ||
      n.size() != pairs.size())
    throw InputError("state file " + in.path() + ": the contact history does not fit this system");
  history_.restore(pairs, std::move(xi), std::move(fn), std::move(n));
  neighbours_.restore(std::move(pairs), std::move(at_build), builds);
}

}  // namespace tangle
