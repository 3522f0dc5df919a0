#include "models/model.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "models/bond.hpp"
#include "models/damping.hpp"
#include "models/dofs.hpp"
#include "models/gravity.hpp"
#include "src/core/errors.hpp"

namespace tangle {
namespace {

/// Work items (bonds + pairs + spheres) below which an evaluation stays serial.
constexpr long kParallelWork = 4096;

/// Assembly of a symmetric matrix made of 6x6 sphere blocks, stored full (both triangles) in
/// compressed columns. Pattern: every diagonal block plus blocks (a,b) and (b,a) of each
/// coupled pair, fixed before any value is added.
class BlockAssembler {
 public:
  /// Lays the pattern out in `out` (reusing its storage) with zero values.
  BlockAssembler(int spheres, const std::vector<std::pair<int, int>>& couplings, Eigen::SparseMatrix<double>& out,
                 int threads)
      : n_(spheres), m_(out) {
    std::vector<int> count(n_ + 1, 1);  // diagonal
    for (const auto& c : couplings) {
      ++count[c.first];
      ++count[c.second];
    }
    start_.assign(n_ + 1, 0);
    for (int b = 0; b < n_; ++b) start_[b + 1] = start_[b] + count[b];
    rows_.resize(start_[n_]);
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (int b = 0; b < n_; ++b) rows_[fill[b]++] = b;
    for (const auto& c : couplings) {
      rows_[fill[c.second]++] = c.first;
      rows_[fill[c.first]++] = c.second;
    }
    // sort and deduplicate each block column, then compact
    std::vector<int> compact;
    compact.reserve(rows_.size());
    std::vector<int> new_start(n_ + 1, 0);
    for (int b = 0; b < n_; ++b) {
      std::sort(rows_.begin() + start_[b], rows_.begin() + start_[b + 1]);
      const auto last = std::unique(rows_.begin() + start_[b], rows_.begin() + start_[b + 1]);
      compact.insert(compact.end(), rows_.begin() + start_[b], last);
      new_start[b + 1] = static_cast<int>(compact.size());
    }
    rows_ = std::move(compact);
    start_ = std::move(new_start);
    const int dofs = kDofsPerSphere * n_;
    m_.resize(dofs, dofs);  // compressed, empty
    m_.resizeNonZeros(kDofsPerSphere * kDofsPerSphere * static_cast<Eigen::Index>(rows_.size()));
    int* outer = m_.outerIndexPtr();
    outer[0] = 0;
    for (int b = 0; b < n_; ++b) {
      const int m = start_[b + 1] - start_[b];
      for (int c = 0; c < kDofsPerSphere; ++c)
        outer[kDofsPerSphere * b + c + 1] = outer[kDofsPerSphere * b + c] + kDofsPerSphere * m;
    }
    int* inner = m_.innerIndexPtr();
    double* values = m_.valuePtr();
#pragma omp parallel for schedule(static) num_threads(threads)
    for (int b = 0; b < n_; ++b)
      for (int c = 0; c < kDofsPerSphere; ++c) {
        const int first = outer[kDofsPerSphere * b + c];
        int* out = inner + first;
        for (int p = start_[b]; p < start_[b + 1]; ++p)
          for (int r = 0; r < kDofsPerSphere; ++r) *out++ = kDofsPerSphere * rows_[p] + r;
        std::fill(values + first, values + outer[kDofsPerSphere * b + c + 1], 0.0);
      }
  }

  /// Block columns [lo, hi) owned by thread t of nt: each value is written by one thread only.
  struct Columns {
    int lo, hi;
    bool has(int b) const { return b >= lo && b < hi; }
  };
  Columns columns(int t, int nt) const {
    return {static_cast<int>(static_cast<long>(n_) * t / nt), static_cast<int>(static_cast<long>(n_) * (t + 1) / nt)};
  }

  /// Add blk (at most 6x6) to the top-left corner of block (a, b) if column b is owned.
  template <class Block>
  void add(Columns own, int a, int b, const Block& blk) {
    if (!own.has(b)) return;
    const auto it = std::lower_bound(rows_.begin() + start_[b], rows_.begin() + start_[b + 1], a);
    TANGLE_DEBUG_ASSERT(it != rows_.begin() + start_[b + 1] && *it == a);
    const int pos = static_cast<int>(it - (rows_.begin() + start_[b]));
    for (int c = 0; c < blk.cols(); ++c) {
      double* v = m_.valuePtr() + m_.outerIndexPtr()[kDofsPerSphere * b + c] + kDofsPerSphere * pos;
      for (int r = 0; r < blk.rows(); ++r) v[r] += blk(r, c);
    }
  }

  /// 2-sphere stencil matrix (12 x 12) onto spheres a, b.
  void add_stencil(Columns own, int a, int b, const Mat12& h) {
    add(own, a, a, h.block<6, 6>(0, 0));
    add(own, a, b, h.block<6, 6>(0, 6));
    add(own, b, a, h.block<6, 6>(6, 0));
    add(own, b, b, h.block<6, 6>(6, 6));
  }

  /// Central contact: +k on the translation blocks (a,a), (b,b), -k on (a,b), (b,a).
  void add_translation_pair(Columns own, int a, int b, const Mat3& k) {
    add(own, a, a, k);
    add(own, b, b, k);
    add(own, a, b, (-k).eval());
    add(own, b, a, (-k).eval());
  }

 private:
  int n_;
  Eigen::SparseMatrix<double>& m_;
  std::vector<int> start_, rows_;  // block pattern: rows of block column b in [start_[b], start_[b+1])
};

bool finite(const Vec3& v) { return v.allFinite(); }

// The two kinds of boundary, seen from a sphere at x of radius r.
BoundaryContact contact_of(const Wall& w, const Vec3& x, double r) { return wall_contact(w, x, r); }
BoundaryContact contact_of(const Rod& c, const Vec3& x, double r) { return rod_contact(c, x, r); }
double overlap_of(const Wall& w, const Vec3& x, double r) { return wall_overlap(w, x, r); }
double overlap_of(const Rod& c, const Vec3& x, double r) { return rod_overlap(c, x, r); }
double d_eff_of(const Wall&, double r) { return 4 * r; }
double d_eff_of(const Rod& c, double r) { return effective_diameter(r, c.radius); }

/// Lay a boundary history out for `boundaries` per sphere: entries of the boundaries it already
/// had are kept, those of appended boundaries start at zero.
void fit(BoundaryHistory& h, std::size_t boundaries, std::size_t spheres) {
  if (h.boundaries == boundaries && h.fn.size() == boundaries * spheres) return;
  TANGLE_CHECK(h.fn.size() == h.boundaries * spheres, "boundary friction history of another sphere count");
  BoundaryHistory g;
  g.boundaries = boundaries;
  g.xi.assign(boundaries * spheres, Vec3::Zero());
  g.fn.assign(boundaries * spheres, 0.0);
  g.n.assign(boundaries * spheres, Vec3::Zero());
  for (std::size_t i = 0; i < spheres; ++i)
    for (std::size_t b = 0; b < std::min(h.boundaries, boundaries); ++b) {
      g.xi[g.at(i, b)] = h.xi[h.at(i, b)];
      g.fn[g.at(i, b)] = h.fn[h.at(i, b)];
      g.n[g.at(i, b)] = h.n[h.at(i, b)];
    }
  h = std::move(g);
}

}  // namespace

// ---- ContactHistory -------------------------------------------------------------------------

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

// ---- construction and checks ---------------------------------------------------------------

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
      throw InputError(sphere_name(i) + ": radius must be positive and finite, got " + std::to_string(sp.radius[i]));
    if (!(std::isfinite(sp.mass[i]) && sp.mass[i] >= 0))
      throw InputError(sphere_name(i) + ": mass must be non-negative and finite, got " + std::to_string(sp.mass[i]));
  }
  if (const std::string problem = state_problem(sp); !problem.empty()) throw InputError(problem);
  for (std::size_t k = 0; k < system.bonds.size(); ++k) {
    const Bond& b = system.bonds[k];
    if (b.i < 0 || b.j < 0 || b.i >= n || b.j >= n || b.i == b.j)
      throw InputError("bond " + std::to_string(k) + ": invalid sphere indices");
    const std::string who = sphere_name(b.i) + ", bond " + std::to_string(k) + " to sphere " + std::to_string(b.j);
    if (!(std::isfinite(b.r0) && b.r0 > 0))
      throw InputError(who + ": rest length must be positive and finite, got " + std::to_string(b.r0));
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
  plastic_.assign(system.bonds.size(), Vec3::Zero());
  bonds_ = !system.bonds.empty();

  const ModelSpec& c = spec;
  bool possible = system.particles.size() > 1;
  if (!possible && system.self_contact && c.self_contact) {
    std::vector<std::size_t> excluded(system.particles.size(), 0);
    for (std::uint64_t key : system.exclusions.keys()) {
      const int i = static_cast<int>(key >> 32);
      ++excluded[sp.particle[i]];
    }
    for (std::size_t p = 0; p < system.particles.size(); ++p) {
      const std::size_t m = system.particles[p].sphere_count;
      if (m * (m - 1) / 2 > excluded[p]) possible = true;
    }
  }
  contact_ = possible;
  const bool boundaries = !spec.walls.empty() || !spec.rods.empty();
  if (contact_ || boundaries) {
    if (!(std::isfinite(c.normal_stiffness) && c.normal_stiffness > 0))
      throw InputError("contact.normal_stiffness must be positive and finite");
    law_ = tangle::normal_law(c.law, c.normal_stiffness);
    damping_beta_ = damping_ratio_from_restitution(c.restitution);
  }
  if ((contact_ || boundaries) && c.friction > 0) {
    if (!(std::isfinite(c.friction) && std::isfinite(c.tangential_ratio) && c.tangential_ratio > 0))
      throw InputError("contact.friction > 0 needs a positive, finite contact.tangential_ratio");
    friction_on_ = true;
    friction_.mu = c.friction;
    friction_.k_t = c.tangential_ratio * c.normal_stiffness;
  }
  for (const WallSpec& w : spec.walls) {
    if (!(w.normal.allFinite() && w.normal.norm() > 0 && w.point.allFinite()))
      throw InputError("wall '" + w.name + "': needs a finite point and a non-zero normal");
    Wall wall;
    wall.name = w.name;
    wall.point = w.point;
    wall.normal = w.normal.normalized();
    walls_.push_back(wall);
  }
  for (const RodSpec& r : spec.rods) {
    if (!(std::isfinite(r.radius) && r.radius > 0 && std::isfinite(r.x) && std::isfinite(r.y)))
      throw InputError("rod '" + r.name + "': needs a finite position and a positive radius");
    Rod rod;
    rod.name = r.name;
    rod.x = r.x;
    rod.y = r.y;
    rod.radius = r.radius;
    rods_.push_back(rod);
  }
  if (spec.gravity) {
    if (!spec.gravity->allFinite()) throw InputError("gravity must be finite");
    gravity_on_ = true;
    gravity_ = *spec.gravity;
  }
  if (bonds_) terms_.push_back("bond");
  if (contact_) terms_.push_back("contact_normal");
  if (friction_on_) terms_.push_back("friction");
  if (!walls_.empty()) terms_.push_back("wall");
  if (!rods_.empty()) terms_.push_back("rod");
  if (gravity_on_) terms_.push_back("gravity");
}

bool Model::has_term(const std::string& name) const {
  return std::find(terms_.begin(), terms_.end(), name) != terms_.end();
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

// ---- explicit path --------------------------------------------------------------------------

ForceStats Model::accumulate_forces(const Spheres& s, const PairList& pairs, ContactHistory& h, double dt,
                                    std::vector<Vec3>& f, std::vector<Vec3>& tau) {
  const std::size_t n = s.size();
  TANGLE_CHECK(n == system_->spheres.size(), "state has a different sphere count than the system");
  TANGLE_CHECK(!contact_ || h.size() == pairs.size(), "contact history is not bound to the pair list");
  f.resize(n);
  tau.resize(n);
  const auto& bonds = system_->bonds;
  const long nb = bonds_ ? static_cast<long>(bonds.size()) : 0;
  const long np = contact_ ? static_cast<long>(pairs.size()) : 0;
  // Small systems (the pair test) run serially: a parallel region costs more than the work.
  const int threads = nb + np + static_cast<long>(n) >= kParallelWork ? omp_get_max_threads() : 1;
  buf_f_.resize(threads);
  buf_t_.resize(threads);
  BoundaryHistory* wall_h = nullptr;
  BoundaryHistory* rod_h = nullptr;
  if (boundary_friction_on()) {
    fit_boundary_history(n);
    wall_h = &boundary_.walls;
    rod_h = &boundary_.rods;
  }
  int active = 0;
  double max_overlap = 0;
#pragma omp parallel num_threads(threads) reduction(+ : active) reduction(max : max_overlap)
  {
    const int t = omp_get_thread_num();
    std::vector<Vec3>& F = buf_f_[t];
    std::vector<Vec3>& T = buf_t_[t];
    F.assign(n, Vec3::Zero());
    T.assign(n, Vec3::Zero());
#pragma omp for schedule(static) nowait
    for (long k = 0; k < nb; ++k) {
      const Bond& b = bonds[k];
      Vec3 p_new;
      const Vec12 g = bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k], &p_new);
      TANGLE_DEBUG_ASSERT(g.allFinite());
      plastic_[k] = p_new;
      F[b.i] -= g.segment<3>(0);
      T[b.i] -= g.segment<3>(3);
      F[b.j] -= g.segment<3>(6);
      T[b.j] -= g.segment<3>(9);
    }
#pragma omp for schedule(static) nowait
    for (long k = 0; k < np; ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      TANGLE_DEBUG_ASSERT(system_->may_contact(a, b));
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
      if (friction_on_) {
        const double la = ra - 0.5 * delta, lb = rb - 0.5 * delta;  // contact-point arms
        const Vec3 vc = vrel + s.omega[b].cross(-lb * nrm) - s.omega[a].cross(la * nrm);
        const Vec3 du = (vc - nrm * nrm.dot(vc)) * dt;
        const Vec3& n_old = h.n[k].squaredNorm() > 0 ? h.n[k] : nrm;
        h.xi[k] = friction_update(friction_, h.xi[k], n_old, nrm, du, fn);
        const Vec3 fa_t = friction_.k_t * h.xi[k];  // spring force on a; -fa_t on b
        fb -= fa_t;
        T[a] += la * nrm.cross(fa_t);
        T[b] += lb * nrm.cross(fa_t);
      }
      h.fn[k] = fn;
      h.n[k] = nrm;
      F[b] += fb;
      F[a] -= fb;
      ++active;
      max_overlap = std::max(max_overlap, delta);
    }
#pragma omp barrier
#pragma omp for schedule(static)
    for (long li = 0; li < static_cast<long>(n); ++li) {
      const std::size_t i = static_cast<std::size_t>(li);
      Vec3 fi = Vec3::Zero(), ti = Vec3::Zero();
      for (int u = 0; u < threads; ++u) {
        fi += buf_f_[u][i];
        ti += buf_t_[u][i];
      }
      if (gravity_on_) fi += s.mass[i] * gravity_;
      const double ri = s.radius[i];
      // Sphere i on each boundary of `list`: normal force, damping, friction (entry at(i, b)
      // of `hist`; no friction when null), the history reset where the contact is open.
      auto on_boundaries = [&](const auto& list, BoundaryHistory* hist) {
        for (std::size_t b = 0; b < list.size(); ++b) {
          const std::size_t k = hist ? hist->at(i, b) : 0;
          if (!list[b].active || overlap_of(list[b], s.x[i], ri) <= 0) {
            if (hist && hist->fn[k] != 0) {
              hist->xi[k].setZero();
              hist->fn[k] = 0;
              hist->n[k].setZero();
            }
            continue;
          }
          const BoundaryContact c = contact_of(list[b], s.x[i], ri);
          const double d_eff = d_eff_of(list[b], ri);
          const double fn = law_.force(c.delta, d_eff);
          fi += fn * c.n;
          if (damping_beta_ > 0)
            fi += normal_damping_force(normal_damping_coefficient(law_, damping_beta_, c.delta, d_eff, s.mass[i]), c.n,
                                       s.v[i] - c.velocity);
          if (hist) {
            const Vec3& n_old = hist->n[k].squaredNorm() > 0 ? hist->n[k] : c.n;
            hist->xi[k] = friction_update(friction_, hist->xi[k], n_old, c.n,
                                          friction_boundary_slip(c, s.v[i], s.omega[i], ri, dt), fn);
            hist->fn[k] = fn;
            hist->n[k] = c.n;
            const Vec6 loads = friction_boundary_loads(friction_, hist->xi[k], c, ri);
            fi += loads.head<3>();
            ti += loads.tail<3>();
          }
          max_overlap = std::max(max_overlap, c.delta);
        }
      };
      on_boundaries(walls_, wall_h);
      on_boundaries(rods_, rod_h);
      f[i] = fi;
      tau[i] = ti;
    }
  }
  return {active, max_overlap};
}

// ---- quasi-static path ----------------------------------------------------------------------

void Model::fit_boundary_history(std::size_t spheres) const {
  fit(boundary_.walls, walls_.size(), spheres);
  fit(boundary_.rods, rods_.size(), spheres);
}

template <class Fn>
void Model::each_boundary_friction(const Spheres& s, std::size_t i, Fn&& fn) const {
  if (!boundary_friction_on() || start_x_.size() != s.size()) return;
  const double r = s.radius[i];
  auto visit = [&](const auto& list, const auto& start, BoundaryHistory& h) {
    // boundaries appended after the increment start carry no friction until the next one
    const std::size_t m = std::min({list.size(), start.size(), h.boundaries});
    for (std::size_t b = 0; b < m; ++b) {
      const std::size_t k = h.at(i, b);
      if (!list[b].active || k >= h.fn.size() || !(h.fn[k] > 0)) continue;
      const FrictionIncrement f = friction_boundary_increment(friction_, contact_of(start[b], start_x_[i], r),
                                                              start_x_[i], start_q_[i], r, h.xi[k], h.fn[k]);
      fn(contact_of(list[b], s.x[i], r).origin, f, h, k);
    }
  };
  visit(walls_, start_walls_, boundary_.walls);
  visit(rods_, start_rods_, boundary_.rods);
}

void Model::set_friction_smoothing(double smoothing) {
  TANGLE_CHECK(smoothing >= 0 && smoothing < 1, "friction smoothing must be in [0, 1)");
  friction_.smoothing = smoothing;
}

void Model::set_increment_start(const Spheres& s) {
  start_x_ = s.x;
  start_q_ = s.q;
  start_walls_ = walls_;
  start_rods_ = rods_;
  if (boundary_friction_on()) fit_boundary_history(s.size());
}

void Model::lag_normal_forces(const Spheres& s, const PairList& pairs, ContactHistory& h) const {
  TANGLE_CHECK(h.size() == pairs.size(), "contact history is not bound to the pair list");
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    h.fn[k] = contact_ ? law_.force(sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]),
                                    effective_diameter(s.radius[a], s.radius[b]))
                       : 0.0;
  }
  boundary_lag_change_ = 0;
  if (!boundary_friction_on()) return;
  const std::size_t n = s.size();
  fit_boundary_history(n);
  auto lag = [&](const auto& list, BoundaryHistory& bh) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t b = 0; b < list.size(); ++b) {
        const double r = s.radius[i];
        const double fn = list[b].active ? law_.force(overlap_of(list[b], s.x[i], r), d_eff_of(list[b], r)) : 0.0;
        double& lagged = bh.fn[bh.at(i, b)];
        boundary_lag_change_ = std::max(boundary_lag_change_, std::abs(fn - lagged));
        lagged = fn;
      }
  };
  lag(walls_, boundary_.walls);
  lag(rods_, boundary_.rods);
}

FrictionIncrement Model::friction_increment(const Spheres& s, int a, int b, std::size_t k,
                                            const ContactHistory& h) const {
  FrictionIncrement fi;
  fi.law = friction_;
  fi.xi0 = h.xi[k];
  fi.Fn = h.fn[k];
  fi.anchor = friction_anchor(start_x_[a], start_q_[a], s.radius[a], start_x_[b], start_q_[b], s.radius[b]);
  return fi;
}

void Model::commit_increment(const Spheres& s, const PairList& pairs, ContactHistory& h) {
  TANGLE_CHECK(h.size() == pairs.size(), "contact history is not bound to the pair list");
  if (friction_on_) {
    TANGLE_CHECK(start_x_.size() == s.size(), "set_increment_start() was not called");
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      h.xi[k] = h.fn[k] > 0 ? friction_qs_committed(friction_increment(s, a, b, k, h), s.x[a], s.q[a], s.x[b], s.q[b])
                            : Vec3::Zero();
    }
  }
  if (boundary_friction_on()) {
    fit_boundary_history(s.size());
    // committed springs of the loaded contacts; every other entry is reset
    std::vector<Vec3> walls(boundary_.walls.xi.size(), Vec3::Zero()), rods(boundary_.rods.xi.size(), Vec3::Zero());
    for (std::size_t i = 0; i < s.size(); ++i)
      each_boundary_friction(s, i, [&](const Vec3& origin, const FrictionIncrement& f, BoundaryHistory& bh,
                                       std::size_t k) {
        (&bh == &boundary_.walls ? walls : rods)[k] = friction_boundary_committed(f, origin, s.x[i], s.q[i]);
      });
    boundary_.walls.xi = std::move(walls);
    boundary_.rods.xi = std::move(rods);
  }
  const auto& bonds = system_->bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k)
    plastic_[k] = bond_plastic_rotation(bonds[k], s.q[bonds[k].i], s.q[bonds[k].j], plastic_[k]);
  lag_normal_forces(s, pairs, h);
  set_increment_start(s);
}

double Model::energy(const Spheres& s, const PairList& pairs, const ContactHistory& h) const {
  check_state(s);
  TANGLE_CHECK(!friction_on_ || (h.size() == pairs.size() && start_x_.size() == s.size()),
               "friction needs a bound contact history and an increment start");
  double e = 0;
  const auto& bonds = system_->bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    e += bond_energy(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]);
  }
  if (contact_) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      e += contact_normal_energy(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
      if (friction_on_ && h.fn[k] > 0)
        e += friction_qs_energy(friction_increment(s, a, b, k, h), s.x[a], s.q[a], s.x[b], s.q[b]);
    }
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (gravity_on_) e += gravity_energy(s.mass[i], gravity_, s.x[i]);
    for (const Wall& w : walls_)
      if (w.active) e += wall_energy(law_, w, s.x[i], s.radius[i]);
    for (const Rod& c : rods_)
      if (c.active) e += rod_energy(law_, c, s.x[i], s.radius[i]);
    each_boundary_friction(s, i, [&](const Vec3& origin, const FrictionIncrement& f, const BoundaryHistory&,
                                     std::size_t) { e += friction_boundary_energy(f, origin, s.x[i], s.q[i]); });
  }
  return e;
}

Eigen::VectorXd Model::gradient(const Spheres& s, const PairList& pairs, const ContactHistory& h) const {
  check_state(s);
  TANGLE_CHECK(!friction_on_ || (h.size() == pairs.size() && start_x_.size() == s.size()),
               "friction needs a bound contact history and an increment start");
  Eigen::VectorXd g = Eigen::VectorXd::Zero(kDofsPerSphere * s.size());
  auto scatter = [&g](int a, int b, const Vec12& gs) {
    g.segment<6>(kDofsPerSphere * a) += gs.head<6>();
    g.segment<6>(kDofsPerSphere * b) += gs.tail<6>();
  };
  const auto& bonds = system_->bonds;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const Bond& b = bonds[k];
    scatter(b.i, b.j, bond_gradient(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]));
  }
  if (contact_) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      scatter(a, b, contact_normal_gradient(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]));
      if (friction_on_ && h.fn[k] > 0)
        scatter(a, b, friction_qs_gradient(friction_increment(s, a, b, k, h), s.x[a], s.q[a], s.x[b], s.q[b]));
    }
  }
  for (std::size_t i = 0; i < s.size(); ++i) {
    auto gi = g.segment<6>(kDofsPerSphere * i);
    if (gravity_on_) gi += gravity_gradient(s.mass[i], gravity_);
    for (const Wall& w : walls_)
      if (w.active) gi += wall_gradient(law_, w, s.x[i], s.radius[i]);
    for (const Rod& c : rods_)
      if (c.active) gi += rod_gradient(law_, c, s.x[i], s.radius[i]);
    each_boundary_friction(s, i, [&](const Vec3& origin, const FrictionIncrement& f, const BoundaryHistory&,
                                     std::size_t) { gi += friction_boundary_gradient(f, origin, s.x[i], s.q[i]); });
  }
  return g;
}

Eigen::SparseMatrix<double> Model::hessian(const Spheres& s, const PairList& pairs, const ContactHistory& h) const {
  Eigen::SparseMatrix<double> H;
  hessian(s, pairs, h, H);
  return H;
}

void Model::hessian(const Spheres& s, const PairList& pairs, const ContactHistory& h,
                    Eigen::SparseMatrix<double>& H) const {
  check_state(s);
  TANGLE_CHECK(!friction_on_ || (h.size() == pairs.size() && start_x_.size() == s.size()),
               "friction needs a bound contact history and an increment start");
  const auto& bonds = system_->bonds;
  const long nb = static_cast<long>(bonds.size());
  const long np = contact_ ? static_cast<long>(pairs.size()) : 0;
  const long n = static_cast<long>(s.size());
  const int threads = nb + np + n >= kParallelWork ? omp_get_max_threads() : 1;
  // Which pairs contribute: 2 = full 12x12 (friction loaded), 1 = translation blocks only.
  std::vector<char> kind(np, 0);
  std::vector<std::pair<int, int>> couplings;
  couplings.reserve(nb + np);
  for (const Bond& b : bonds) couplings.emplace_back(b.i, b.j);
  for (long k = 0; k < np; ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    if (friction_on_ && h.fn[k] > 0)
      kind[k] = 2;
    else if (sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]) > 0)
      kind[k] = 1;
    if (kind[k]) couplings.emplace_back(a, b);
  }
  const bool boundaries = !walls_.empty() || !rods_.empty();
  std::vector<Mat12>& bond_h = hess_bond_;
  std::vector<Mat12>& pair_h = hess_pair_;
  std::vector<Mat6>& sphere_k = hess_sphere_;
  std::vector<BondInputs>& bond_in = hess_bond_inputs_;
  if (bond_in.size() != static_cast<std::size_t>(nb)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();  // matches nothing: computed first time
    bond_in.assign(nb, BondInputs{Vec3::Constant(nan), Vec3::Constant(nan), Vec3::Constant(nan),
                                  Eigen::Vector4d::Constant(nan), Eigen::Vector4d::Constant(nan)});
  }
  bond_h.resize(nb);
  pair_h.resize(np);
  sphere_k.resize(boundaries ? n : 0);
#pragma omp parallel num_threads(threads)
  {
#pragma omp for schedule(static) nowait
    for (long k = 0; k < nb; ++k) {
      const Bond& b = bonds[k];
      const BondInputs in{s.x[b.i], s.x[b.j], plastic_[k], s.q[b.i].coeffs(), s.q[b.j].coeffs()};
      if (in == bond_in[k]) continue;
      bond_in[k] = in;
      bond_h[k] = bond_hessian(b, s.x[b.i], s.q[b.i], s.x[b.j], s.q[b.j], plastic_[k]);
    }
#pragma omp for schedule(static) nowait
    for (long k = 0; k < np; ++k) {
      const int a = pairs[k].first, b = pairs[k].second;
      if (kind[k] == 2) {
        pair_h[k] = friction_qs_hessian(friction_increment(s, a, b, k, h), s.x[a], s.q[a], s.x[b], s.q[b]) +
                    contact_normal_hessian(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
      } else if (kind[k] == 1) {
        pair_h[k].topLeftCorner<3, 3>() = contact_normal_block(law_, s.x[a], s.radius[a], s.x[b], s.radius[b]);
      }
    }
    if (boundaries) {
#pragma omp for schedule(static)
      for (long i = 0; i < n; ++i) {
        Mat6 k = Mat6::Zero();
        for (const Wall& w : walls_)
          if (w.active) k += wall_hessian(law_, w, s.x[i], s.radius[i]);
        for (const Rod& c : rods_)
          if (c.active) k += rod_hessian(law_, c, s.x[i], s.radius[i]);
        each_boundary_friction(s, i, [&](const Vec3& origin, const FrictionIncrement& f, const BoundaryHistory&,
                                         std::size_t) { k += friction_boundary_hessian(f, origin, s.x[i], s.q[i]); });
        sphere_k[i] = k;
      }
    }
  }
  // Scatter: every thread visits all stencils in the same order and writes only the block
  // columns it owns, so the sums are the same for any thread count.
  BlockAssembler assembler(static_cast<int>(n), couplings, H, threads);
#pragma omp parallel num_threads(threads)
  {
    const BlockAssembler::Columns own = assembler.columns(omp_get_thread_num(), omp_get_num_threads());
    for (long k = 0; k < nb; ++k) assembler.add_stencil(own, bonds[k].i, bonds[k].j, bond_h[k]);
    for (long k = 0; k < np; ++k) {
      if (kind[k] == 2) assembler.add_stencil(own, pairs[k].first, pairs[k].second, pair_h[k]);
      if (kind[k] == 1)
        assembler.add_translation_pair(own, pairs[k].first, pairs[k].second, pair_h[k].topLeftCorner<3, 3>());
    }
    for (long i = own.lo; i < std::min<long>(own.hi, static_cast<long>(sphere_k.size())); ++i)
      assembler.add(own, int(i), int(i), sphere_k[i]);
  }
}

}  // namespace tangle
