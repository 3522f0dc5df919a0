#include "models/boundary_term.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "models/damping.hpp"
#include "src/core/errors.hpp"
#include "src/core/neighbours.hpp"

namespace tangle {
namespace {

struct BoundaryState : TermState {
  std::vector<int> first, boundary;
  std::vector<BoundaryContactHistory> history;
  std::vector<Vec3> x_at_search, boundary_at_search;
  std::vector<double> extent_at_search;
};

std::vector<std::unique_ptr<Boundary>> clones(const std::vector<std::unique_ptr<Boundary>>& list) {
  std::vector<std::unique_ptr<Boundary>> out;
  for (const auto& b : list) out.push_back(b->clone());
  return out;
}

std::uint64_t candidate_key(std::size_t sphere, std::size_t boundary) {
  return (static_cast<std::uint64_t>(sphere) << 32) | static_cast<std::uint64_t>(boundary);
}

}  // namespace

BoundaryTerm::BoundaryTerm(const System& system, std::vector<std::unique_ptr<Boundary>> boundaries,
                           const NormalLaw& law, const FrictionLaw& friction, double damping_beta, double skin)
    : system_(system),
      boundaries_(std::move(boundaries)),
      law_(law),
      friction_(friction),
      damping_beta_(damping_beta),
      skin_(skin),
      first_(system.spheres.size() + 1, 0),
      reaction_(boundaries_.size(), Vec3::Zero()) {
  TANGLE_CHECK(skin >= 0 && std::isfinite(skin), "boundary contact skin must be finite and non-negative");
}

std::vector<std::string> BoundaryTerm::names() const {
  std::vector<std::string> out;
  if (friction_.mu > 0) out.push_back("friction");
  for (const auto& b : boundaries_)
    if (std::find(out.begin(), out.end(), b->kind()) == out.end()) out.push_back(b->kind());
  return out;
}

bool BoundaryTerm::contacts_stale(const Spheres& s) const {
  if (x_at_search_.size() != s.size() || boundary_at_search_.size() != boundaries_.size() ||
      extent_at_search_.size() != boundaries_.size())
    return true;
  const double limit2 = 0.25 * skin_ * skin_;
  for (std::size_t b = 0; b < boundaries_.size(); ++b)
    if ((boundaries_[b]->position() - boundary_at_search_[b]).squaredNorm() > limit2 ||
        boundaries_[b]->extent() != extent_at_search_[b])
      return true;
  return moved_beyond(s.x, x_at_search_, 0.5 * skin_);
}

void BoundaryTerm::find_contacts(const Spheres& s) {
  std::unordered_map<std::uint64_t, std::size_t> old;
  for (std::size_t i = 0; i + 1 < first_.size() && i < s.size(); ++i)
    for (int c = first_[i]; c < first_[i + 1]; ++c) old.emplace(candidate_key(i, boundary_[c]), c);
  std::vector<int> first(s.size() + 1, 0), boundary;
  std::vector<BoundaryContactHistory> history;
  for (std::size_t i = 0; i < s.size(); ++i) {
    for (std::size_t b = 0; b < boundaries_.size(); ++b) {
      if (!(boundaries_[b]->overlap(s.x[i], s.radius[i]) > -skin_)) continue;
      boundary.push_back(static_cast<int>(b));
      const auto it = old.find(candidate_key(i, b));
      history.push_back(it == old.end() ? BoundaryContactHistory{} : history_[it->second]);
    }
    first[i + 1] = static_cast<int>(boundary.size());
  }
  first_ = std::move(first);
  boundary_ = std::move(boundary);
  history_ = std::move(history);
  x_at_search_ = s.x;
  boundary_at_search_.clear();
  extent_at_search_.clear();
  for (const auto& b : boundaries_) {
    boundary_at_search_.push_back(b->position());
    extent_at_search_.push_back(b->extent());
  }
}

template <class Fn>
void BoundaryTerm::each_candidate(std::size_t i, Fn&& fn) const {
  if (i + 1 >= first_.size()) return;
  for (int c = first_[i]; c < first_[i + 1]; ++c)
    if (boundaries_[boundary_[c]]->active) fn(static_cast<std::size_t>(c), *boundaries_[boundary_[c]]);
}

// ---- explicit path ----------------------------------------------------------------------------

void BoundaryTerm::begin_forces(int threads) {
  reaction_by_thread_.assign(threads, std::vector<Vec3>(boundaries_.size(), Vec3::Zero()));
}

void BoundaryTerm::add_sphere_forces(const Spheres& s, std::size_t i, double dt, Vec3& fi, Vec3& ti,
                                     ForceBuffers& buf) {
  if (i + 1 >= first_.size()) return;
  const double ri = s.radius[i];
  for (int c = first_[i]; c < first_[i + 1]; ++c) {
    const Boundary& wall = *boundaries_[boundary_[c]];
    BoundaryContactHistory& h = history_[c];
    if (!wall.active || wall.overlap(s.x[i], ri) <= 0) {
      h = BoundaryContactHistory{};  // the contact is open: its spring is gone
      continue;
    }
    const BoundaryContact contact = wall.contact(s.x[i], ri);
    const double d_eff = wall.effective_diameter(ri);
    const double fn = law_.force(contact.delta, d_eff);
    Vec3 force = fn * contact.n;
    if (damping_beta_ > 0)
      force += normal_damping_force(normal_damping_coefficient(law_, damping_beta_, contact.delta, d_eff, s.mass[i]),
                                    contact.n, s.v[i] - contact.velocity);
    if (friction_.mu > 0) {
      const Vec3& n_old = h.n.squaredNorm() > 0 ? h.n : contact.n;
      h.xi = friction_update(friction_, h.xi, n_old, contact.n,
                             friction_boundary_slip(contact, s.v[i], s.omega[i], ri, dt), fn);
      const Vec6 loads = friction_boundary_loads(friction_, h.xi, contact, ri);
      force += loads.head<3>();
      ti += loads.tail<3>();
    }
    h.fn = fn;
    h.n = contact.n;
    fi += force;
    reaction_by_thread_[buf.thread][boundary_[c]] += force;
    buf.stats.max_overlap = std::max(buf.stats.max_overlap, contact.delta);
  }
}

void BoundaryTerm::end_forces() {
  reaction_.assign(boundaries_.size(), Vec3::Zero());
  for (const auto& by_boundary : reaction_by_thread_)
    for (std::size_t b = 0; b < by_boundary.size(); ++b) reaction_[b] += by_boundary[b];
}

// ---- quasi-static path ------------------------------------------------------------------------

bool BoundaryTerm::friction_increment(const Spheres& s, const IncrementStart& start, std::size_t i, std::size_t c,
                                      FrictionIncrement& out) const {
  // A boundary appended after the increment start carries no friction until the next one.
  const std::size_t b = static_cast<std::size_t>(boundary_[c]);
  if (!(friction_.mu > 0) || b >= start_.size() || !(history_[c].fn > 0) || start.x.size() != s.size()) return false;
  const double r = s.radius[i];
  out = friction_boundary_increment(friction_, start_[b]->contact(start.x[i], r), start.x[i], start.q[i], r,
                                    history_[c].xi, history_[c].fn);
  return true;
}

void BoundaryTerm::add_energy(const Spheres& s, const IncrementStart& start, double& e) const {
  for (std::size_t i = 0; i < s.size(); ++i)
    each_candidate(i, [&](std::size_t c, const Boundary& b) {
      e += boundary_normal_energy(law_, b, s.x[i], s.radius[i]);
      FrictionIncrement f;
      if (friction_increment(s, start, i, c, f))
        e += friction_boundary_energy(f, b.contact(s.x[i], s.radius[i]).origin, s.x[i], s.q[i]);
    });
}

void BoundaryTerm::add_gradient(const Spheres& s, const IncrementStart& start, Eigen::VectorXd& g) const {
  for (std::size_t i = 0; i < s.size(); ++i) {
    auto gi = g.segment<6>(kDofsPerSphere * i);
    each_candidate(i, [&](std::size_t c, const Boundary& b) {
      gi += boundary_normal_gradient(law_, b, s.x[i], s.radius[i]);
      FrictionIncrement f;
      if (friction_increment(s, start, i, c, f))
        gi += friction_boundary_gradient(f, b.contact(s.x[i], s.radius[i]).origin, s.x[i], s.q[i]);
    });
  }
}

Vec3 BoundaryTerm::reaction(const Spheres& s, const IncrementStart& start, std::size_t b) const {
  Vec3 r = Vec3::Zero();
  for (std::size_t i = 0; i < s.size(); ++i)
    each_candidate(i, [&](std::size_t c, const Boundary& wall) {
      if (static_cast<std::size_t>(boundary_[c]) != b) return;
      r -= boundary_normal_gradient(law_, wall, s.x[i], s.radius[i]).head<3>();
      FrictionIncrement f;
      if (friction_increment(s, start, i, c, f))
        r -= friction_boundary_gradient(f, wall.contact(s.x[i], s.radius[i]).origin, s.x[i], s.q[i]).head<3>();
    });
  return r;
}

void BoundaryTerm::compute_hessian(const Spheres& s, const IncrementStart& start, int threads,
                                   std::vector<std::pair<int, int>>&) const {
  hess_.clear();
  for (std::size_t i = 0; i + 1 < first_.size(); ++i)
    if (first_[i + 1] > first_[i]) hess_.emplace_back(static_cast<int>(i), Mat6::Zero());
  const long m = static_cast<long>(hess_.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long k = 0; k < m; ++k) {
    const std::size_t i = static_cast<std::size_t>(hess_[k].first);
    Mat6& h = hess_[k].second;
    each_candidate(i, [&](std::size_t c, const Boundary& b) {
      h += boundary_normal_hessian(law_, b, s.x[i], s.radius[i]);
      FrictionIncrement f;
      if (friction_increment(s, start, i, c, f))
        h += friction_boundary_hessian(f, b.contact(s.x[i], s.radius[i]).origin, s.x[i], s.q[i]);
    });
  }
}

void BoundaryTerm::scatter_hessian(BlockAssembler& assembly, BlockAssembler::Columns own) const {
  for (const auto& [i, h] : hess_) assembly.add(own, i, i, h);
}

void BoundaryTerm::begin_increment(const Spheres&) { start_ = clones(boundaries_); }

void BoundaryTerm::commit_increment(const Spheres& s, const IncrementStart& start) {
  // Committed springs of the loaded contacts; every other spring is reset.
  std::vector<Vec3> committed(history_.size(), Vec3::Zero());
  for (std::size_t i = 0; i < s.size(); ++i)
    each_candidate(i, [&](std::size_t c, const Boundary& b) {
      FrictionIncrement f;
      if (friction_increment(s, start, i, c, f))
        committed[c] = friction_boundary_committed(f, b.contact(s.x[i], s.radius[i]).origin, s.x[i], s.q[i]);
    });
  for (std::size_t c = 0; c < history_.size(); ++c) history_[c].xi = committed[c];
}

void BoundaryTerm::lag(const Spheres& s) {
  for (std::size_t i = 0; i + 1 < first_.size(); ++i)
    for (int c = first_[i]; c < first_[i + 1]; ++c) {
      const Boundary& b = *boundaries_[boundary_[c]];
      const double r = s.radius[i];
      history_[c].fn = b.active ? law_.force(b.overlap(s.x[i], r), b.effective_diameter(r)) : 0.0;
    }
}

void BoundaryTerm::read_lag(double* out) const {
  for (std::size_t c = 0; c < history_.size(); ++c) out[c] = history_[c].fn;
}

void BoundaryTerm::write_lag(const double* in) {
  for (std::size_t c = 0; c < history_.size(); ++c) history_[c].fn = in[c];
}

double BoundaryTerm::largest_slide(const Spheres& s, const IncrementStart& start) const {
  double slide = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    each_candidate(i, [&](std::size_t c, const Boundary& b) {
      FrictionIncrement f;
      if (!friction_increment(s, start, i, c, f)) return;
      const Vec3 origin = b.contact(s.x[i], s.radius[i]).origin;
      slide = std::max(slide, (friction_qs_spring(f, origin, Quat::Identity(), s.x[i], s.q[i]) - f.xi0).norm());
    });
  return slide;
}

double BoundaryTerm::max_overlap(const Spheres& s) const {
  double m = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    each_candidate(i, [&](std::size_t, const Boundary& b) { m = std::max(m, b.overlap(s.x[i], s.radius[i])); });
  return m;
}

std::unique_ptr<TermState> BoundaryTerm::save() const {
  auto state = std::make_unique<BoundaryState>();
  state->first = first_;
  state->boundary = boundary_;
  state->history = history_;
  state->x_at_search = x_at_search_;
  state->boundary_at_search = boundary_at_search_;
  state->extent_at_search = extent_at_search_;
  return state;
}

void BoundaryTerm::restore(const TermState& state) {
  const auto& saved = static_cast<const BoundaryState&>(state);
  first_ = saved.first;
  boundary_ = saved.boundary;
  history_ = saved.history;
  x_at_search_ = saved.x_at_search;
  boundary_at_search_ = saved.boundary_at_search;
  extent_at_search_ = saved.extent_at_search;
}

void BoundaryTerm::add(std::unique_ptr<Boundary> boundary) {
  boundaries_.push_back(std::move(boundary));
  reaction_.resize(boundaries_.size(), Vec3::Zero());
}

int BoundaryTerm::candidate_sphere(std::size_t c) const {
  const auto it = std::upper_bound(first_.begin(), first_.end(), static_cast<int>(c));
  return static_cast<int>(it - first_.begin()) - 1;
}

const BoundaryContactHistory* BoundaryTerm::contact(int sphere, std::size_t boundary) const {
  if (sphere < 0 || static_cast<std::size_t>(sphere) + 1 >= first_.size()) return nullptr;
  for (int c = first_[sphere]; c < first_[sphere + 1]; ++c)
    if (static_cast<std::size_t>(boundary_[c]) == boundary) return &history_[c];
  return nullptr;
}

void BoundaryTerm::write_state(StateWriter& out) const {
  out.section("boundary contacts");
  out.put(static_cast<std::int64_t>(boundaries_.size()));
  for (const auto& b : boundaries_) {
    out.put(b->name());
    out.put(b->position());
    out.put(b->extent());
    out.put(b->velocity);
    out.put(static_cast<std::int64_t>(b->active));
  }
  out.put(first_);
  out.put(boundary_);
  std::vector<Vec3> xi, n;
  std::vector<double> fn;
  for (const BoundaryContactHistory& h : history_) {
    xi.push_back(h.xi);
    fn.push_back(h.fn);
    n.push_back(h.n);
  }
  out.put(xi);
  out.put(fn);
  out.put(n);
  out.put(x_at_search_);
  out.put(boundary_at_search_);
  out.put(reaction_);
}

void BoundaryTerm::read_state(StateReader& in) {
  in.section("boundary contacts");
  auto damaged = [&](const std::string& what) {
    return InputError("state file " + in.path() + ": " + what + " (a state of another scene, or damaged)");
  };
  if (in.get_int() != static_cast<std::int64_t>(boundaries_.size())) throw damaged("another number of boundaries");
  for (const auto& b : boundaries_) {
    if (in.get_string() != b->name()) throw damaged("another boundary in place of '" + b->name() + "'");
    b->set_position(in.get_vec3());
    const double extent = in.get_double();
    try {
      b->set_extent(extent);
    } catch (const InputError& e) {
      throw damaged(e.what());
    }
    b->velocity = in.get_vec3();
    b->active = in.get_int() != 0;
  }
  std::vector<int> first = in.get_int32s(), boundary = in.get_int32s();
  std::vector<Vec3> xi = in.get_vec3s();
  std::vector<double> fn = in.get_doubles();
  std::vector<Vec3> n = in.get_vec3s();
  std::vector<Vec3> x_at_search = in.get_vec3s(), boundary_at_search = in.get_vec3s(), reaction = in.get_vec3s();
  const std::size_t candidates = boundary.size();
  if (first.size() != system_.spheres.size() + 1 || xi.size() != candidates || fn.size() != candidates ||
      n.size() != candidates || reaction.size() != boundaries_.size() ||
      boundary_at_search.size() != boundaries_.size() || x_at_search.size() != system_.spheres.size())
    throw damaged("contact candidates that do not fit this system");
  for (int b : boundary)
    if (b < 0 || b >= static_cast<int>(boundaries_.size())) throw damaged("a candidate of a missing boundary");
  history_.resize(candidates);
  for (std::size_t c = 0; c < candidates; ++c) history_[c] = {xi[c], fn[c], n[c]};
  first_ = std::move(first);
  boundary_ = std::move(boundary);
  x_at_search_ = std::move(x_at_search);
  boundary_at_search_ = std::move(boundary_at_search);
  // The candidates were searched at the extents the state holds.
  extent_at_search_.clear();
  for (const auto& b : boundaries_) extent_at_search_.push_back(b->extent());
  reaction_ = std::move(reaction);
}

}  // namespace tangle
