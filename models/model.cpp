#include "models/model.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

#include "models/damping.hpp"
#include "models/dofs.hpp"
#include "models/gravity.hpp"
#include "src/core/errors.hpp"
#include "src/core/parallel.hpp"
#include "src/core/text.hpp"

namespace tangle {
namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

/// Whether spheres of the system can ever touch each other: two particles, or one whose
/// spheres are not all excluded from self-contact.
bool contact_possible(const System& system, bool self_contact) {
  if (system.particles.size() > 1) return true;
  if (!self_contact) return false;
  std::vector<std::size_t> excluded(system.particles.size(), 0);
  for (std::uint64_t key : system.exclusions.keys()) ++excluded[system.spheres.particle[static_cast<int>(key >> 32)]];
  for (std::size_t p = 0; p < system.particles.size(); ++p) {
    const std::size_t m = system.particles[p].sphere_count;
    if (m * (m - 1) / 2 > excluded[p]) return true;
  }
  return false;
}

double default_skin(const System& system, double skin) {
  if (skin > 0) return skin;
  double d = HUGE_VAL;
  for (double r : system.spheres.radius) d = std::min(d, 2 * r);
  return std::isfinite(d) ? 0.25 * d : 0.0;
}

/// What every term of a model shares.
struct TermInputs {
  const System& system;
  const ModelSpec& spec;
  const NormalLaw& law;
  const FrictionLaw& friction;
  double damping_beta;
  double skin;
};

/// One row of the table of terms: the term a model of this system and spec needs, or null.
using TermMaker = std::unique_ptr<Term> (*)(const TermInputs&);

std::unique_ptr<Term> make_bonds(const TermInputs& in) {
  if (in.system.bonds.empty()) return nullptr;
  return std::make_unique<BondTerm>(in.system);
}

std::unique_ptr<Term> make_sphere_contacts(const TermInputs& in) {
  if (!contact_possible(in.system, in.spec.self_contact)) return nullptr;
  return std::make_unique<SphereContactTerm>(in.system, in.law, in.friction, in.damping_beta, in.skin,
                                             in.spec.self_contact);
}

std::unique_ptr<Term> make_gravity(const TermInputs& in) {
  if (!in.spec.gravity) return nullptr;
  if (!in.spec.gravity->allFinite()) throw InputError("gravity must be finite");
  return std::make_unique<GravityTerm>(*in.spec.gravity);
}

std::unique_ptr<Term> make_boundaries(const TermInputs& in) {
  std::vector<std::unique_ptr<Boundary>> list;
  for (const WallSpec& w : in.spec.walls) list.push_back(std::make_unique<Wall>(w.name, w.point, w.normal));
  for (const RodSpec& r : in.spec.rods) list.push_back(std::make_unique<Rod>(r.name, r.x, r.y, r.radius, r.bottom));
  if (list.empty()) return nullptr;
  return std::make_unique<BoundaryTerm>(in.system, std::move(list), in.law, in.friction, in.damping_beta, in.skin);
}

/// The table of terms, in the order they are evaluated (and their forces summed).
constexpr TermMaker kTermTable[] = {
    make_bonds,
    make_sphere_contacts,
    make_gravity,
    make_boundaries,
};

}  // namespace

std::string Model::sphere_name(int i) const {
  const auto& sp = system_->spheres;
  const int p = (i >= 0 && static_cast<std::size_t>(i) < sp.size()) ? sp.particle[i] : -1;
  if (p < 0 || static_cast<std::size_t>(p) >= system_->particles.size())
    return "sphere " + std::to_string(i) + " (no particle)";
  const Particle& P = system_->particles[p];
  return "particle '" + P.name + "' (#" + std::to_string(p) + "), sphere " + std::to_string(i - P.first_sphere) +
         " (global sphere " + std::to_string(i) + ")";
}

Model::Model(const System& system, const ModelSpec& spec) : system_(&system) {
  const Spheres& sp = system.spheres;
  const int n = static_cast<int>(sp.size());
  for (int i = 0; i < n; ++i) {
    if (!(std::isfinite(sp.radius[i]) && sp.radius[i] > 0))
      throw InputError(sphere_name(i) + ": radius must be positive and finite, got " + number_text(sp.radius[i]));
    if (!(std::isfinite(sp.mass[i]) && sp.mass[i] >= 0))
      throw InputError(sphere_name(i) + ": mass must be non-negative and finite, got " + number_text(sp.mass[i]));
  }
  if (const std::string problem = state_problem(sp); !problem.empty()) throw InputError(problem);
  for (std::size_t k = 0; k < system.bonds.size(); ++k) {
    const Bond& b = system.bonds[k];
    if (b.i < 0 || b.j < 0 || b.i >= n || b.j >= n || b.i == b.j)
      throw InputError("bond " + std::to_string(k) + ": invalid sphere indices");
    const std::string who = sphere_name(b.i) + ", bond " + std::to_string(k) + " to sphere " + std::to_string(b.j);
    if (!(std::isfinite(b.r0) && b.r0 > 0))
      throw InputError(who + ": rest length must be positive and finite, got " + number_text(b.r0));
    const double ks[5] = {b.k_r, b.k_s, b.k_b1, b.k_b2, b.k_t};
    for (double v : ks)
      if (!(std::isfinite(v) && v >= 0)) throw InputError(who + ": stiffness must be non-negative and finite");
    if (!(b.yield_moment > 0)) throw InputError(who + ": yield moment must be positive (inf = elastic)");
    const bool ref_ok = finite(b.b_i) && finite(b.b_j) && std::abs(b.b_i.norm() - b.r0) <= 1e-9 * b.r0 &&
                        std::abs(b.b_j.norm() - b.r0) <= 1e-9 * b.r0 && b.Q0.coeffs().allFinite() &&
                        std::abs(b.Q0.norm() - 1) < 1e-9 && std::abs(b.e1.norm() - 1) < 1e-9 &&
                        std::abs(b.e2.norm() - 1) < 1e-9 && std::abs(b.t.norm() - 1) < 1e-9;
    if (!ref_ok) throw InputError(who + ": inconsistent reference data (b_i, b_j, Q0, e1, e2, t)");
  }
  const bool contact = contact_possible(system, spec.self_contact);
  const bool boundaries = !spec.walls.empty() || !spec.rods.empty();
  if (contact || boundaries) {
    if (!(std::isfinite(spec.normal_stiffness) && spec.normal_stiffness > 0))
      throw InputError("key 'contact.normal_stiffness' = " + number_text(spec.normal_stiffness) +
                       ": must be positive and finite [N/m]");
    law_ = tangle::normal_law(spec.law, spec.normal_stiffness);
    damping_beta_ = damping_ratio_from_restitution(spec.restitution);
    if (spec.friction > 0) {
      if (!(std::isfinite(spec.friction) && std::isfinite(spec.tangential_ratio) && spec.tangential_ratio > 0))
        throw InputError("contact.friction > 0 needs a positive, finite contact.tangential_ratio");
      friction_.mu = spec.friction;
      friction_.k_t = spec.tangential_ratio * spec.normal_stiffness;
    }
  }
  if (!(spec.skin >= 0 && std::isfinite(spec.skin)))
    throw InputError("key 'solver.skin' = " + number_text(spec.skin) + ": must be finite and >= 0 [m]");
  skin_ = default_skin(system, spec.skin);
  const TermInputs inputs{system, spec, law_, friction_, damping_beta_, skin_};
  for (TermMaker make : kTermTable)
    if (std::unique_ptr<Term> term = make(inputs)) terms_.push_back(std::move(term));
  for (const auto& term : terms_) {
    if (auto* b = dynamic_cast<BondTerm*>(term.get())) bonds_ = b;
    if (auto* c = dynamic_cast<SphereContactTerm*>(term.get())) contacts_ = c;
    if (auto* b = dynamic_cast<BoundaryTerm*>(term.get())) boundary_term_ = b;
  }
  find_contacts(system.spheres);
  begin_increment(system.spheres);
}

std::vector<std::string> Model::term_names() const {
  std::vector<std::string> names;
  for (const auto& term : terms_)
    for (const std::string& n : term->names())
      if (std::find(names.begin(), names.end(), n) == names.end()) names.push_back(n);
  return names;
}

bool Model::has_friction() const { return friction_.mu > 0 && (contacts_ || boundary_term_); }

void Model::set_friction_smoothing(double smoothing) {
  TANGLE_CHECK(smoothing >= 0 && smoothing < 1, "friction smoothing must be in [0, 1)");
  friction_.smoothing = smoothing;
}

void Model::add_boundary(std::unique_ptr<Boundary> boundary) {
  if (!boundary_term_) {
    if (!law_.kind)
      throw InputError("a boundary needs the contact law: the model was made without contact or boundaries");
    auto term = std::make_unique<BoundaryTerm>(*system_, std::vector<std::unique_ptr<Boundary>>{}, law_, friction_,
                                               damping_beta_, skin_);
    boundary_term_ = term.get();
    terms_.push_back(std::move(term));
  }
  boundary_term_->add(std::move(boundary));
}

const PairList& Model::pairs() const {
  static const PairList none;
  return contacts_ ? contacts_->pairs() : none;
}

const std::vector<Vec3>& Model::plastic_rotations() const {
  static const std::vector<Vec3> none;
  return bonds_ ? bonds_->plastic_rotations() : none;
}

std::string Model::state_problem(const Spheres& s) const {
  TANGLE_CHECK(s.size() == system_->spheres.size(), "state has a different sphere count than the system");
  for (std::size_t k = 0; k < s.size(); ++k) {
    const int i = static_cast<int>(k);
    if (!finite(s.x[k])) return sphere_name(i) + ": non-finite position";
    if (!s.q[k].coeffs().allFinite() || std::abs(s.q[k].norm() - 1) > 1e-6)
      return sphere_name(i) + ": orientation is not a finite unit quaternion";
    if (!finite(s.v[k]) || !finite(s.omega[k])) return sphere_name(i) + ": non-finite velocity";
  }
  return "";
}

void Model::check_state(const Spheres& s) const {
  const std::string problem = state_problem(s);
  if (!problem.empty()) throw InvariantError(problem);
}

int Model::threads_for(std::size_t spheres) const {
  std::size_t work = spheres;
  for (const auto& term : terms_) work += term->stencil_count();
  return threads_for_work(work);
}

// ---- contact search ---------------------------------------------------------------------------

bool Model::contacts_stale(const Spheres& s) const {
  for (const auto& term : terms_)
    if (term->contacts_stale(s)) return true;
  return false;
}

void Model::find_contacts(const Spheres& s) {
  for (const auto& term : terms_) term->find_contacts(s);
}

bool Model::update_contacts(const Spheres& s) {
  if (!contacts_stale(s)) return false;
  find_contacts(s);
  return true;
}

// ---- explicit path ----------------------------------------------------------------------------

ForceStats Model::accumulate_forces(const Spheres& s, double dt, std::vector<Vec3>& f, std::vector<Vec3>& tau) {
  const std::size_t n = s.size();
  TANGLE_CHECK(n == system_->spheres.size(), "state has a different sphere count than the system");
  f.resize(n);
  tau.resize(n);
  const int threads = threads_for(n);
  buf_f_.resize(threads);
  buf_t_.resize(threads);
  stats_.assign(threads, ForceStats{});
  for (const auto& term : terms_) term->begin_forces(threads);
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    // The buffers are zero between calls: the sum below clears what it has read, which saves
    // a separate pass over them.
    std::vector<Vec3>& F = buf_f_[t];
    std::vector<Vec3>& T = buf_t_[t];
    if (F.size() != n) F.assign(n, Vec3::Zero());
    if (T.size() != n) T.assign(n, Vec3::Zero());
    ForceBuffers buffers{F.data(), T.data(), stats_[t], t};
    for (const auto& term : terms_) term->add_stencil_forces(s, dt, buffers);
#pragma omp barrier
#pragma omp for schedule(static)
    for (long li = 0; li < static_cast<long>(n); ++li) {
      const std::size_t i = static_cast<std::size_t>(li);
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (int u = 0; u < threads; ++u) {
        fi += buf_f_[u][i];
        ti += buf_t_[u][i];
        buf_f_[u][i].setZero();
        buf_t_[u][i].setZero();
      }
      for (const auto& term : terms_) term->add_sphere_forces(s, i, dt, fi, ti, buffers);
      f[i] = fi;
      tau[i] = ti;
    }
  }
  for (const auto& term : terms_) term->end_forces();
  ForceStats total;
  for (const ForceStats& st : stats_) {
    total.active_contacts += st.active_contacts;
    total.max_overlap = std::max(total.max_overlap, st.max_overlap);
  }
  return total;
}

// ---- quasi-static path ------------------------------------------------------------------------

void Model::begin_increment(const Spheres& s) {
  start_.x = s.x;
  start_.q = s.q;
  for (const auto& term : terms_) term->begin_increment(s);
}

void Model::lag_normal_forces(const Spheres& s) {
  for (const auto& term : terms_) term->lag(s);
}

Eigen::VectorXd Model::lagged_normal_forces() const {
  std::size_t size = 0;
  for (const auto& term : terms_) size += term->lag_size();
  Eigen::VectorXd fn(static_cast<Eigen::Index>(size));
  double* at = fn.data();
  for (const auto& term : terms_) {
    term->read_lag(at);
    at += term->lag_size();
  }
  return fn;
}

void Model::set_lagged_normal_forces(const Eigen::VectorXd& fn) {
  std::size_t size = 0;
  for (const auto& term : terms_) size += term->lag_size();
  TANGLE_CHECK(static_cast<std::size_t>(fn.size()) == size, "lagged normal forces of another contact set");
  const double* at = fn.data();
  for (const auto& term : terms_) {
    term->write_lag(at);
    at += term->lag_size();
  }
}

void Model::commit_increment(const Spheres& s) {
  TANGLE_CHECK(start_.x.size() == s.size(), "the increment start has another sphere count");
  for (const auto& term : terms_) term->commit_increment(s, start_);
  lag_normal_forces(s);
  begin_increment(s);
}

double Model::largest_slide(const Spheres& s) const {
  double slide = 0;
  for (const auto& term : terms_) slide = std::max(slide, term->largest_slide(s, start_));
  return slide;
}

double Model::max_overlap(const Spheres& s) const {
  double m = 0;
  for (const auto& term : terms_) m = std::max(m, term->max_overlap(s));
  return m;
}

double Model::energy(const Spheres& s) const {
  check_state(s);
  double e = 0;
  for (const auto& term : terms_) term->add_energy(s, start_, e);
  return e;
}

Eigen::VectorXd Model::gradient(const Spheres& s) const {
  check_state(s);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(kDofsPerSphere * s.size());
  for (const auto& term : terms_) term->add_gradient(s, start_, g);
  return g;
}

Eigen::SparseMatrix<double> Model::hessian(const Spheres& s) const {
  Eigen::SparseMatrix<double> H;
  hessian(s, H);
  return H;
}

void Model::hessian(const Spheres& s, Eigen::SparseMatrix<double>& H) const {
  check_state(s);
  const int threads = threads_for(s.size());
  std::vector<std::pair<int, int>> couplings;
  for (const auto& term : terms_) term->compute_hessian(s, start_, threads, couplings);
  // Scatter: every thread visits all stencils in the same order and writes only the block
  // columns it owns, so the sums are the same for any thread count.
  BlockAssembler assembler(static_cast<int>(s.size()), couplings, H, threads);
#pragma omp parallel num_threads(threads)
  {
    const BlockAssembler::Columns own = assembler.columns(omp_get_thread_num(), omp_get_num_threads());
    for (const auto& term : terms_) term->scatter_hessian(assembler, own);
  }
}

void Model::add_projection(const Spheres& s, Eigen::SparseMatrix<double>& H) const {
  for (const auto& term : terms_) term->add_projection(s, H);
}

ModelState Model::save() const {
  ModelState state;
  for (const auto& term : terms_) state.terms_.push_back(term->save());
  state.start_ = start_;
  return state;
}

void Model::write_state(StateWriter& out) const {
  out.section("model");
  out.put(static_cast<std::int64_t>(terms_.size()));
  for (const auto& term : terms_) {
    std::string names;
    for (const std::string& n : term->names()) names += n + " ";
    out.put(names);
    term->write_state(out);
  }
}

void Model::read_state(StateReader& in) {
  in.section("model");
  const std::int64_t count = in.get_int();
  if (count != static_cast<std::int64_t>(terms_.size()))
    throw InputError("state file " + in.path() + ": written by a model of " + std::to_string(count) +
                     " terms, this one has " + std::to_string(terms_.size()));
  for (const auto& term : terms_) {
    std::string names;
    for (const std::string& n : term->names()) names += n + " ";
    const std::string saved = in.get_string();
    if (saved != names)
      throw InputError("state file " + in.path() + ": a term '" + saved + "' where this model has '" + names + "'");
    term->read_state(in);
  }
}

void Model::restore(const ModelState& state) {
  TANGLE_CHECK(state.terms_.size() == terms_.size(), "a state saved from another model");
  for (std::size_t k = 0; k < terms_.size(); ++k)
    if (state.terms_[k]) terms_[k]->restore(*state.terms_[k]);
  start_ = state.start_;
}

}  // namespace tangle
