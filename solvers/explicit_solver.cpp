#include "solvers/explicit_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/rotation.hpp"
#include "src/core/errors.hpp"
#include "src/core/parallel.hpp"
#include "src/core/text.hpp"

namespace tangle {

double ramp_integral(double t, double ramp_time) {
  if (ramp_time <= 0) return t;
  if (t >= ramp_time) return t - 0.5 * ramp_time;  // the ramp covers half its time
  const double x = std::max(0.0, t / ramp_time);
  return ramp_time * (x * x * x - 0.5 * x * x * x * x);
}

Vec3 Motion::displacement_at(double t) const {
  return t > start ? Vec3(velocity * ramp_integral(t - start, ramp_time)) : Vec3::Zero();
}

std::vector<OptionProblem> ExplicitOptions::problems() const {
  std::vector<OptionProblem> p;
  check_solver_option("time_step", time_step, p);
  check_solver_option("safety", safety, p);
  check_solver_option("local_damping", local_damping, p);
  return p;
}

ExplicitOptions explicit_options(const ValueTable& solver) {
  ExplicitOptions o;
  o.time_step = solver.number("time_step");
  o.safety = solver.number("safety");
  o.local_damping = solver.number("local_damping");
  return o;
}

double stable_time_step(const System& system, const Model& model, double contact_overlap) {
  const Spheres& s = system.spheres;
  double dt = std::numeric_limits<double>::infinity();
  for (const Bond& b : system.bonds) {
    const double m = std::min(s.mass[b.i], s.mass[b.j]);
    const double inertia = std::min(s.inertia[b.i], s.inertia[b.j]);
    const double k_rot = std::max({b.k_b1, b.k_b2, b.k_t}) + 0.25 * b.k_s * b.r0 * b.r0;
    dt = std::min({dt, std::sqrt(m / std::max(b.k_r, b.k_s)), std::sqrt(inertia / k_rot)});
  }
  const bool contacts = model.has_contact() || model.has_boundaries();
  if (contacts) {
    for (std::size_t i = 0; i < s.size(); ++i) {
      const double d = 2 * s.radius[i];
      // Sphere-sphere (d_eff = d) and sphere-plane (d_eff = 2d, stiffer for Hertz at equal overlap).
      const double k = std::max(model.normal_law().stiffness(contact_overlap * d, d),
                                model.normal_law().stiffness(contact_overlap * d, 2 * d)) +
                       model.friction_law().k_t;
      dt = std::min(dt, std::sqrt(0.5 * s.mass[i] / k));
    }
  }
  return dt;
}

void scale_masses(Spheres& spheres, double factor) {
  TANGLE_CHECK(factor > 0 && std::isfinite(factor), "mass scale must be positive");
  for (double& m : spheres.mass) m *= factor;
  for (double& j : spheres.inertia) j *= factor;
}

ExplicitSolver::ExplicitSolver(System& system, Model& model, std::vector<PrescribedGroup> groups,
                               const ExplicitOptions& options)
    : system_(system), model_(model), groups_(std::move(groups)), options_((options.validate(), options)) {
  const std::size_t n = system_.spheres.size();
  model_.check_state(system_.spheres);
  dt_stable_ = stable_time_step(system_, model_);
  if (options_.time_step > 0) {
    if (options_.time_step > dt_stable_)
      throw InputError("key 'solver.time_step' = " + number_text(options_.time_step) +
                       ": above the stable estimate " + number_text(dt_stable_) +
                       " s of the stiffest bond or contact (reduce it, or scale the masses up)");
    dt_ = options_.time_step;
  } else {
    dt_ = options_.safety * dt_stable_;
  }
  TANGLE_CHECK(std::isfinite(dt_) && dt_ > 0, "no finite stable time step (no bonds and no contacts?)");
  prescribed_.assign(n, 0);
  for (const PrescribedGroup& g : groups_)
    for (int i : g.spheres) prescribed_[i] = 1;
  external_.assign(n, Vec3::Zero());
  kick_v_.resize(n);
  kick_omega_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    kick_v_[i] = 0.5 * dt_ / system_.spheres.mass[i];
    kick_omega_[i] = 0.5 * dt_ / system_.spheres.inertia[i];
  }
  impose_prescribed();
  compute_forces();
}

void ExplicitSolver::impose_prescribed() {
  Spheres& s = system_.spheres;
  for (const PrescribedGroup& g : groups_) {
    // Velocity over the coming step such that x(t + dt) = x(0) + displacement_at(t + dt).
    const Vec3 v = (g.motion.displacement_at(time_ + dt_) - g.motion.displacement_at(time_)) / dt_;
    for (int i : g.spheres) {
      s.v[i] = v;
      s.omega[i].setZero();
    }
  }
  // Boundaries likewise: the displacement of the coming step, moved with the spheres.
  BoundaryTerm* term = model_.boundary_contacts();
  boundary_steps_.resize(boundary_motions_.size());
  for (std::size_t k = 0; k < boundary_motions_.size(); ++k) {
    const auto& [index, motion] = boundary_motions_[k];
    boundary_steps_[k] = motion.displacement_at(time_ + dt_) - motion.displacement_at(time_);
    term->boundaries()[index]->velocity = boundary_steps_[k] / dt_;
  }
}

void ExplicitSolver::move_boundaries() {
  BoundaryTerm* term = model_.boundary_contacts();
  for (std::size_t k = 0; k < boundary_motions_.size(); ++k)
    term->boundaries()[boundary_motions_[k].first]->translate(boundary_steps_[k]);
}

void ExplicitSolver::set_local_damping(double alpha) {
  ExplicitOptions o = options_;
  o.local_damping = alpha;
  o.validate();
  options_ = o;
}

void ExplicitSolver::set_group_motion(const std::string& name, const Vec3& velocity, double ramp_time) {
  TANGLE_CHECK(velocity.allFinite() && ramp_time >= 0, "group motion needs a finite velocity and ramp time");
  for (PrescribedGroup& g : groups_)
    if (g.name == name) g.motion = Motion{velocity, ramp_time, time_};
  group(name);  // names a missing group
  impose_prescribed();
}

void ExplicitSolver::set_boundary_motion(std::size_t index, const Vec3& velocity, double ramp_time) {
  BoundaryTerm* term = model_.boundary_contacts();
  TANGLE_CHECK(term && index < term->boundaries().size(), "no boundary " + std::to_string(index) + " to move");
  TANGLE_CHECK(velocity.allFinite() && ramp_time >= 0, "boundary motion needs a finite velocity and ramp time");
  const Motion motion{velocity, ramp_time, time_};
  auto it = std::find_if(boundary_motions_.begin(), boundary_motions_.end(),
                         [&](const auto& m) { return m.first == index; });
  if (it == boundary_motions_.end())
    boundary_motions_.emplace_back(index, motion);
  else
    it->second = motion;
  impose_prescribed();
}

void ExplicitSolver::compute_forces() {
  compute_model_forces();
  const long n = static_cast<long>(f_.size());
  // Per sphere, so parallel on large systems with the same bits at any thread count.
#pragma omp parallel for schedule(static) num_threads(threads_for_work(f_.size()))
  for (long i = 0; i < n; ++i) add_external_and_damping(i);
}

void ExplicitSolver::compute_model_forces() {
  model_.update_contacts(system_.spheres);
  stats_ = model_.accumulate_forces(system_.spheres, dt_, f_, tau_);
}

void ExplicitSolver::add_external_and_damping(long i) {
  const Spheres& s = system_.spheres;
  const double alpha = options_.local_damping;
  f_[i] += external_[i];
  if (alpha > 0 && !prescribed_[i]) {
    for (int a = 0; a < 3; ++a) {
      if (s.v[i][a] != 0) f_[i][a] -= alpha * std::abs(f_[i][a]) * (s.v[i][a] > 0 ? 1 : -1);
      if (s.omega[i][a] != 0) tau_[i][a] -= alpha * std::abs(tau_[i][a]) * (s.omega[i][a] > 0 ? 1 : -1);
    }
  }
}

void ExplicitSolver::step() {
  Spheres& s = system_.spheres;
  const long n = static_cast<long>(s.size());
  // Per-sphere updates are independent: parallel on large systems, same bits at any thread count.
  const int threads = threads_for_work(s.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    if (!prescribed_[i]) {
      s.v[i] += kick_v_[i] * f_[i];
      s.omega[i] += kick_omega_[i] * tau_[i];
    }
    s.x[i] += dt_ * s.v[i];
    if (!prescribed_[i]) {
      s.q[i] = exp_map(dt_ * s.omega[i]) * s.q[i];
      s.q[i].coeffs() *= 1 / s.q[i].norm();  // one division, not four
    }
  }
  time_ += dt_;
  ++steps_;
  move_boundaries();
  compute_model_forces();
  // The rest of compute_forces and the closing half kick, in one pass over the spheres.
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    add_external_and_damping(i);
    if (prescribed_[i]) continue;
    s.v[i] += kick_v_[i] * f_[i];
    s.omega[i] += kick_omega_[i] * tau_[i];
  }
  impose_prescribed();
}

const PrescribedGroup& ExplicitSolver::group(const std::string& name) const {
  for (const PrescribedGroup& g : groups_)
    if (g.name == name) return g;
  throw InvariantError("no prescribed group named '" + name + "'");
}

Vec3 ExplicitSolver::reaction(const std::string& name) const {
  Vec3 total = Vec3::Zero();
  for (int i : group(name).spheres) total -= f_[i];
  return total;
}

void ExplicitSolver::set_external_force(int sphere, const Vec3& force) {
  TANGLE_CHECK(sphere >= 0 && sphere < static_cast<int>(external_.size()), "external force on a missing sphere");
  external_[sphere] = force;
}

double ExplicitSolver::kinetic_energy() const {
  const Spheres& s = system_.spheres;
  double e = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    e += 0.5 * (s.mass[i] * s.v[i].squaredNorm() + s.inertia[i] * s.omega[i].squaredNorm());
  return e;
}

double ExplicitSolver::potential_energy() const { return model_.energy(system_.spheres); }

namespace {
void put_motion(StateWriter& out, const Motion& m) {
  out.put(m.velocity);
  out.put(m.ramp_time);
  out.put(m.start);
}
Motion get_motion(StateReader& in) {
  Motion m;
  m.velocity = in.get_vec3();
  m.ramp_time = in.get_double();
  m.start = in.get_double();
  return m;
}
}  // namespace

void ExplicitSolver::write_state(StateWriter& out) const {
  out.section("explicit solver");
  out.put(dt_);
  out.put(options_.local_damping);
  out.put(time_);
  out.put(static_cast<std::int64_t>(steps_));
  out.put(f_);
  out.put(tau_);
  out.put(external_);
  out.put(static_cast<std::int64_t>(stats_.active_contacts));
  out.put(stats_.max_overlap);
  out.put(static_cast<std::int64_t>(groups_.size()));
  for (const PrescribedGroup& g : groups_) {
    out.put(g.name);
    put_motion(out, g.motion);
  }
  out.put(static_cast<std::int64_t>(boundary_motions_.size()));
  for (const auto& [index, motion] : boundary_motions_) {
    out.put(static_cast<std::int64_t>(index));
    put_motion(out, motion);
  }
  out.put(boundary_steps_);
}

void ExplicitSolver::read_state(StateReader& in) {
  in.section("explicit solver");
  const double dt = in.get_double();
  if (dt != dt_)
    throw InputError("state file " + in.path() + ": written with the time step " + number_text(dt, 17) +
                     " s, this run's is " + number_text(dt_, 17) + " s (resume with the scene and settings of the run)");
  set_local_damping(in.get_double());
  time_ = in.get_double();
  steps_ = static_cast<long>(in.get_int());
  std::vector<Vec3> f = in.get_vec3s(), tau = in.get_vec3s(), external = in.get_vec3s();
  if (f.size() != f_.size() || tau.size() != tau_.size() || external.size() != external_.size())
    throw InputError("state file " + in.path() + ": the forces do not fit this system");
  f_ = std::move(f);
  tau_ = std::move(tau);
  external_ = std::move(external);
  stats_.active_contacts = static_cast<int>(in.get_int());
  stats_.max_overlap = in.get_double();
  const std::int64_t groups = in.get_int();
  if (groups != static_cast<std::int64_t>(groups_.size()))
    throw InputError("state file " + in.path() + ": another set of prescribed groups");
  for (PrescribedGroup& g : groups_) {
    if (in.get_string() != g.name) throw InputError("state file " + in.path() + ": another set of prescribed groups");
    g.motion = get_motion(in);
  }
  const std::int64_t moving = in.get_int();
  const BoundaryTerm* term = model_.boundary_contacts();
  boundary_motions_.clear();
  for (std::int64_t k = 0; k < moving; ++k) {
    const std::int64_t index = in.get_int();
    if (!term || index < 0 || index >= static_cast<std::int64_t>(term->boundaries().size()))
      throw InputError("state file " + in.path() + ": moves a boundary this model does not have");
    boundary_motions_.emplace_back(static_cast<std::size_t>(index), get_motion(in));
  }
  boundary_steps_ = in.get_vec3s();
  if (boundary_steps_.size() != boundary_motions_.size())
    throw InputError("state file " + in.path() + ": damaged boundary motions");
}

}  // namespace tangle
