#include "solvers/quasistatic_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include <Eigen/QR>

#include "models/friction.hpp"
#include "models/rotation.hpp"
#include "src/core/errors.hpp"

namespace tangle {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

DofMask make_mask(const System& system, const std::vector<DrivenGroup>& groups) {
  DofMask mask(system.spheres.size());
  for (const DrivenGroup& g : groups)
    for (int i : g.spheres) mask.fix_sphere(i);
  return mask;
}

NewtonOptions newton_options(const QuasiStaticOptions& o) {
  NewtonOptions n;
  n.rtol = o.tolerance;
  n.max_iterations = o.max_iterations;
  // Residual test only: a free particle barely touching has near-floppy modes along which the
  // Newton decrement stays large while the forces are at rounding level; the stability check
  // guards against stopping off a minimum.
  n.decrement_tolerance = std::numeric_limits<double>::infinity();
  n.max_step = o.max_step;
  n.check_stability = false;  // of the proximal problem: solve_once() checks the model's own
  return n;
}

/// Clears the problem's motion bound (ModelProblem::set_motion_bound) when it leaves scope.
struct MotionBoundScope {
  ModelProblem& problem;
  ~MotionBoundScope() { problem.clear_motion_bound(); }
};

constexpr double kStiffGrowth = 256;  ///< largest relaxation step length with friction, over snap_step

NewtonOptions descent_options(const QuasiStaticOptions& o) {
  NewtonOptions n = newton_options(o);
  n.check_stability = true;  // it minimises the model's problem itself
  return n;
}

KinsolOptions kinsol_options(const QuasiStaticOptions& o) {
  KinsolOptions k;
  k.rtol = o.tolerance;
  k.max_iterations = o.max_iterations;
  k.check_stability = false;
  k.jacobian_regularization = o.kinsol_regularization;
  return k;
}

void add_counts(SolveResult& total, const SolveResult& r) {
  total.iterations += r.iterations;
  total.linear_solves += r.linear_solves;
  total.shifts += r.shifts;
  total.function_evaluations += r.function_evaluations;
  total.steepest_descent_steps += r.steepest_descent_steps;
}

}  // namespace

std::vector<OptionProblem> QuasiStaticOptions::problems() const {
  std::vector<OptionProblem> p;
  for (const auto& [name, value] : std::vector<std::pair<const char*, double>>{
           {"increment", increment}, {"min_increment", min_increment}, {"max_increment", max_increment},
           {"tolerance", tolerance}, {"max_iterations", double(max_iterations)},
           {"friction_iterations", double(friction_iterations)}, {"friction_tolerance", friction_tolerance},
           {"friction_smoothing", friction_smoothing}, {"max_slip", max_slip}})
    check_solver_option(name, value, p);
  if (!(min_increment <= increment))
    p.push_back({"solver.min_increment", num(min_increment), "must not exceed solver.increment = " + num(increment), "-"});
  if (!(max_increment >= increment))
    p.push_back({"solver.max_increment", num(max_increment), "must not be below solver.increment = " + num(increment), "-"});
  auto internal = [&](const char* name, double value, bool ok, const char* what) {
    if (!ok) p.push_back({std::string("quasi-static option ") + name, num(value), what, ""});
  };
  internal("load_scale", load_scale, load_scale > 0 && std::isfinite(load_scale), "must be finite and > 0");
  internal("growth", growth, growth >= 1 && std::isfinite(growth), "must be finite and >= 1");
  internal("easy_iterations", easy_iterations, easy_iterations >= 1, "must be >= 1");
  internal("max_step", max_step, max_step > 0, "must be > 0");
  internal("jump_factor", jump_factor, jump_factor > 1 && std::isfinite(jump_factor), "must be finite and > 1");
  internal("kinsol_regularization", kinsol_regularization,
           kinsol_regularization >= 0 && std::isfinite(kinsol_regularization), "must be finite and >= 0");
  internal("proximal_stiffness", proximal_stiffness, proximal_stiffness >= 0 && std::isfinite(proximal_stiffness),
           "must be finite and >= 0");
  internal("proximal_iterations", proximal_iterations, proximal_iterations >= 1, "must be >= 1");
  internal("snap_step", snap_step, snap_step > 0 && std::isfinite(snap_step), "must be finite and > 0");
  internal("snap_steps", snap_steps, snap_steps >= 1, "must be >= 1");
  return p;
}

QuasiStaticOptions quasistatic_options(const ValueTable& solver, double load_scale) {
  QuasiStaticOptions o;
  o.nonlinear = solver.text("nonlinear") == "kinsol" ? QuasiStaticOptions::Nonlinear::Kinsol
                                                      : QuasiStaticOptions::Nonlinear::Newton;
  o.load_scale = load_scale;
  o.increment = solver.number("increment");
  o.min_increment = solver.number("min_increment");
  o.max_increment = solver.number("max_increment");
  o.tolerance = solver.number("tolerance");
  o.max_iterations = static_cast<int>(solver.integer("max_iterations"));
  o.friction_iterations = static_cast<int>(solver.integer("friction_iterations"));
  o.friction_tolerance = solver.number("friction_tolerance");
  o.friction_smoothing = solver.number("friction_smoothing");
  o.predictor = solver.flag("predictor");
  o.cross_check = solver.flag("cross_check");
  o.max_slip = solver.number("max_slip");
  return o;
}

ProximalProblem::ProximalProblem(MinimizationProblem& inner, double stiffness) : inner_(inner) {
  set_stiffness(stiffness);
  const std::vector<bool> rot = inner.rotation_mask();
  translation_.resize(inner.size());
  for (Index i = 0; i < inner.size(); ++i) translation_[i] = rot[static_cast<std::size_t>(i)] ? 0.0 : 1.0;
  offset_ = Vector::Zero(inner.size());
  saved_ = offset_;
}

void ProximalProblem::set_stiffness(double k) {
  TANGLE_CHECK(k >= 0 && std::isfinite(k), "proximal stiffness must be finite and >= 0");
  k_ = k;
}

double ProximalProblem::energy() { return inner_.energy() + 0.5 * k_ * offset_.squaredNorm(); }

void ProximalProblem::gradient(Vector& g) {
  inner_.gradient(g);
  g += k_ * offset_;
}

void ProximalProblem::add_diagonal(SparseMatrix& H) const {
  if (!(k_ > 0)) return;
  for (Index i = 0; i < H.rows(); ++i)
    if (translation_[i] > 0) H.coeffRef(i, i) += k_;
}

void ProximalProblem::hessian(SparseMatrix& H) {
  inner_.hessian(H);
  add_diagonal(H);
}

void ProximalProblem::exact_hessian(SparseMatrix& H) {
  inner_.exact_hessian(H);
  add_diagonal(H);
}

void ProximalProblem::apply_step(const Vector& du) {
  inner_.apply_step(du);
  offset_ += du.cwiseProduct(translation_);
}

void ProximalProblem::save() {
  inner_.save();
  saved_ = offset_;
}

void ProximalProblem::restore() {
  inner_.restore();
  offset_ = saved_;
}

QuasiStaticSolver::QuasiStaticSolver(System& system, Model& model, std::vector<DrivenGroup> groups,
                                     const QuasiStaticOptions& options, ProblemScales scales)
    : system_(system),
      model_(model),
      groups_((options.validate(), std::move(groups))),
      options_(options),
      nonlinear_(options.nonlinear),
      scales_(scales),
      mask_(make_mask(system, groups_)),
      problem_(system, model, mask_, scales),
      proximal_(problem_, options.proximal_stiffness * scales.force / scales.length),
      newton_(newton_options(options)),
      descent_(descent_options(options)),
      kinsol_(kinsol_options(options)),
      du_(options.increment * options.load_scale),
      min_increment_(options.min_increment * options.load_scale),
      max_increment_(options.max_increment * options.load_scale) {
  TANGLE_CHECK(scales.force > 0 && scales.length > 0, "problem scales must be positive");
  model_.check_state(system_.spheres);
  prescribed_.assign(system_.spheres.size(), 0);
  for (const DrivenGroup& g : groups_) {
    max_rate_ = std::max(max_rate_, g.rate.norm());
    for (int i : g.spheres) prescribed_[i] = 1;
  }
  model_.set_friction_smoothing(options_.friction_smoothing);
  model_.find_contacts(system_.spheres);
  if ((model_.has_contact() || model_.has_boundaries()) && max_rate_ > 0) increment_cap_ = model_.skin() / max_rate_;
  model_.begin_increment(system_.spheres);
  model_.lag_normal_forces(system_.spheres);
  update_reactions();
}

void QuasiStaticSolver::update_reactions() {
  gradient_ = problem_.full_gradient();
  forces_.assign(system_.spheres.size(), Vec3::Zero());
  for (std::size_t i = 0; i < forces_.size(); ++i) forces_[i] = -gradient_.segment<3>(kDofsPerSphere * i);
}

double QuasiStaticSolver::load_force() const {
  double p = 0;
  for (const DrivenGroup& g : groups_) p += reaction(g.name).dot(g.rate);
  return p;
}

Vec3 QuasiStaticSolver::reaction(const std::string& name) const {
  for (const DrivenGroup& g : groups_)
    if (g.name == name) {
      Vec3 r = Vec3::Zero();
      for (int i : g.spheres) r += gradient_.segment<3>(kDofsPerSphere * i);
      return r;
    }
  throw InvariantError("no driven group named '" + name + "'");
}

std::vector<ContactState> QuasiStaticSolver::states_now() const {
  const SphereContactTerm* contacts = model_.sphere_contacts();
  return contacts ? contacts->states(system_.spheres, model_.increment_start()) : std::vector<ContactState>{};
}

std::vector<ContactState> QuasiStaticSolver::contact_states() const {
  // At the last equilibrium the increment start is that state: the committed springs tell.
  const SphereContactTerm* contacts = model_.sphere_contacts();
  return contacts ? contacts->committed_states() : std::vector<ContactState>{};
}

double QuasiStaticSolver::max_overlap() const { return model_.max_overlap(system_.spheres); }

SolveResult QuasiStaticSolver::solve_once() {
  // Proximal iteration: each step a strongly convex minimisation about the last iterate; the
  // equilibrium is accepted on the residual of the model's problem (the proximal force
  // k_p (x - x_ref) of the last step is part of it), so the term leaves no bias.
  SolveResult total;
  const Eigen::VectorXd fscale = problem_.dof_force_scales();
  Eigen::VectorXd g;
  const double k_p = options_.proximal_stiffness * scales_.force / scales_.length;
  for (int k = 1;; ++k) {
    proximal_.set_stiffness(k_p * std::pow(0.1, k - 1));
    proximal_.set_anchor();
    SolveResult r;
    if (nonlinear_ == QuasiStaticOptions::Nonlinear::Kinsol) {
      const double e_start = proximal_.energy();
      r = kinsol_.solve(proximal_);
      if (!r.converged || !(proximal_.energy() <= e_start + 1e-12 * std::abs(e_start))) {
        // KINSOL's line search on |F| stalls where a barely touching body moves along a soft mode
        // into contacts whose force grows as delta^3/2 (or it ends above the step's starting
        // energy: a root that is no minimiser of the step): the Newton minimiser takes the step
        // from the same start, and KINSOL must then converge from its result.
        add_counts(total, r);
        proximal_.restore();
        const SolveResult m = newton_.solve(proximal_);
        add_counts(total, m);
        ++kinsol_fallbacks_;
        if (m.converged) r = kinsol_.solve(proximal_);
        else r = m;
      }
    } else {
      r = newton_.solve(proximal_);
    }
    add_counts(total, r);
    problem_.gradient(g);
    r.residual = g.size() ? g.cwiseAbs().maxCoeff() : 0.0;
    r.scaled_residual = scaled_max_norm(g, fscale);
    r.energy = problem_.energy();
    r.iterations = total.iterations;
    r.linear_solves = total.linear_solves;
    r.shifts = total.shifts;
    r.function_evaluations = total.function_evaluations;
    r.steepest_descent_steps = total.steepest_descent_steps;
    if (!r.converged) return r;
    if (r.scaled_residual <= options_.tolerance) {
      std::string diagnosis;
      r.stability = check_stability(problem_, stability_cholesky_, newton_.options().stability_shift, &diagnosis);
      r.diagnosis = r.stability == Stability::Unstable ? diagnosis : std::string();
      return r;
    }
    if (k >= options_.proximal_iterations) {
      r.converged = false;
      r.reason = "the proximal iteration did not reach the tolerance in " + std::to_string(k) +
                 " steps (scaled residual " + num(r.scaled_residual) + ")";
      r.diagnosis = "residual dominated by " + dominant_dofs(problem_, g, fscale);
      return r;
    }
  }
}

std::string QuasiStaticSolver::contact_diagnosis(const std::string& dofs) const {
  // The most loaded contacts of the spheres named first in the dof diagnosis.
  const PairList& pairs = model_.pairs();
  const SphereContactTerm* contacts = model_.sphere_contacts();
  const Spheres& s = system_.spheres;
  std::vector<std::pair<double, std::size_t>> loaded;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int a = pairs[k].first, b = pairs[k].second;
    const double delta = sphere_overlap(s.x[a], s.radius[a], s.x[b], s.radius[b]);
    if (delta > 0) loaded.emplace_back(delta, k);
  }
  std::sort(loaded.rbegin(), loaded.rend());
  std::string out;
  const std::size_t shown = std::min<std::size_t>(3, loaded.size());
  for (std::size_t j = 0; j < shown; ++j) {
    const auto [a, b] = pairs[loaded[j].second];
    out += (j ? "; " : "") + problem_.sphere_name(a) + " - " + problem_.sphere_name(b) + ": overlap " +
           num(loaded[j].first / scales_.length) + " d, F_n " + num(contacts->history().fn[loaded[j].second]) + " N";
  }
  std::string text = dofs.empty() ? std::string("no residual diagnosis") : dofs;
  if (!out.empty()) text += "; most compressed contacts: " + out;
  return text;
}

double QuasiStaticSolver::free_motion(const std::vector<Vec3>& from) const {
  const Spheres& s = system_.spheres;
  double m = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (!prescribed_[i]) m = std::max(m, (s.x[i] - from[i]).norm());
  return m;
}

double QuasiStaticSolver::jump_bound(double du) const {
  // A force at the residual tolerance moves a free body by up to tolerance F / k_p in one
  // proximal step: motion within that is no jump.
  const double k_p = options_.proximal_stiffness * scales_.force / scales_.length;
  const double noise = std::max(1e-3 * scales_.length, k_p > 0 ? options_.tolerance * scales_.force / k_p : 0.0);
  return options_.jump_factor * max_rate_ * du + noise;
}

QuasiStaticSolver::Attempt QuasiStaticSolver::try_increment(double du, IncrementRecord& rec, bool accept_jump,
                                                            bool dry_run) {
  Spheres& s = system_.spheres;
  const std::vector<Vec3> x0 = s.x;
  const std::vector<Quat> q0 = s.q;
  const ModelState m0 = model_.save();
  const Eigen::VectorXd g0 = gradient_;
  const std::vector<Vec3> f0 = forces_;
  auto fail = [&](const std::string& why) {
    s.x = x0;
    s.q = q0;
    model_.restore(m0);
    gradient_ = g0;
    forces_ = f0;
    Attempt a;
    a.why = why;
    return a;
  };
  const bool friction = model_.has_friction();
  const bool at_floor = at_increment_floor(du);
  const double bound = jump_bound(du);
  const bool jump_fails = !at_floor || !accept_jump;
  auto jump_fail = [&]() {
    const double motion = free_motion(x0);
    Attempt a = fail("jump past a limit point (a free sphere moved " + num(motion / scales_.length) +
                     " length scales): locating it");
    a.jump = true;
    return a;
  };
  // Without friction, where a jump fails the attempt, a minimiser (or a descent from a saddle)
  // that moves a sphere beyond the bound stops there: it would descend all the way to the far
  // equilibrium only to be refused, and a descent that does not end within max_iterations is a
  // jump, not a marginal state (only a slide at the Coulomb cap is flat enough to be one). With
  // friction, a Newton path along a slide at the cap can leave the bound and come back to an
  // equilibrium near the start: no bound (its jumps are found at the end).
  const MotionBoundScope bound_scope{problem_};
  if (jump_fails && !friction) problem_.set_motion_bound(x0, bound);
  const double e_start = model_.energy(s);
  std::vector<Vec3> r_start;
  for (const DrivenGroup& g : groups_) r_start.push_back(reaction(g.name));

  for (const DrivenGroup& g : groups_)
    for (int i : g.spheres) s.x[i] += du * g.rate;
  // The predicted state: the free spheres on the last smooth increment's secant (first-order
  // continuation; where there is none, where they were).
  Spheres predicted = s;
  double secant_motion = 0;  // largest sphere motion of the prediction [m]
  if (!secant_x_.empty() && du > 0)
    for (std::size_t i = 0; i < s.size(); ++i)
      if (!prescribed_[i]) {
        secant_motion = std::max(secant_motion, du * secant_x_[i].norm());
        predicted.x[i] += du * secant_x_[i];
        predicted.q[i] = (exp_map(du * secant_w_[i]) * predicted.q[i]).normalized();
      }
  if (options_.predictor && secant_motion > 0 && secant_motion < 0.1 * bound &&
      model_.energy(predicted) < model_.energy(s)) {
    // The minimisation starts there when that lowers the incremental energy. Only the start
    // changes, not the equilibrium sought (the motion is measured from x0).
    s.x = predicted.x;
    s.q = predicted.q;
  }
  if (model_.update_contacts(s)) ++rec.rebuilds;
  // The lag of the first solve: F_n of the predicted state, whichever start the minimisation
  // takes, so that a contact closing in the increment starts with the normal force the
  // continued motion gives it. From F_n = 0 the first solve is frictionless there: a body held
  // only by friction within the cone (theta 120, mu 0.3: B's first contacts 12 deg off the pull
  // axis, inside the 16.7 deg cone) slides out of it in that solve, and the fixed point stays
  // on the root F_n = 0 (0.001 N against the explicit path's 2.5 N).
  model_.lag_normal_forces(predicted);
  SolveResult last;
  for (int pass = 0;; ++pass) {
    int fi = 0;
    bool settled = false;
    std::vector<Eigen::VectorXd> lag_x, lag_r;  // Anderson history: lags F_n and residuals Phi(F_n) - F_n
    while (fi < options_.friction_iterations) {
      ++fi;
      last = solve_once();
      ++rec.solves;
      rec.iterations += last.iterations;
      rec.linear_solves += last.linear_solves;
      rec.shifts += last.shifts;
      if (last.left_region) return jump_fail();
      if (!last.converged || !std::isfinite(last.energy) || !std::isfinite(last.residual))
        return fail("no convergence (" + last.reason + "); " +
                    contact_diagnosis(last.diagnosis.empty() ? std::string() : last.diagnosis));
      if (!friction) {
        settled = true;
        break;
      }
      const Eigen::VectorXd f = model_.lagged_normal_forces();
      model_.lag_normal_forces(s);
      const Eigen::VectorXd r = model_.lagged_normal_forces() - f;
      const double change = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
      // Settled when the friction force the lag moves, mu |dF_n|, is negligible: a contact
      // sitting on the Coulomb cap may flip stick/slip with no change of force.
      if (model_.friction_law().mu * change <= options_.friction_tolerance * scales_.force) {
        settled = true;
        break;
      }
      // Anderson acceleration of the lag: near a frictional limit the plain fixed point
      // F_n <- Phi(F_n) = F_n(solution) has a gain of magnitude 1 or more when every contact of a
      // body slips (its position along the slide follows the friction forces, which follow
      // F_n); the next lag combines the last few so that the residual Phi(F_n) - F_n of the
      // linearised map vanishes (a secant method on the fixed point; F_n >= 0).
      lag_x.push_back(f);
      lag_r.push_back(r);
      if (lag_x.size() > 4) {
        lag_x.erase(lag_x.begin());
        lag_r.erase(lag_r.begin());
      }
      const int m = int(lag_x.size()) - 1;
      Eigen::VectorXd next = f + r;
      if (m > 0) {
        Eigen::MatrixXd dX(f.size(), m), dR(f.size(), m);
        for (int j = 0; j < m; ++j) {
          dX.col(j) = lag_x[j + 1] - lag_x[j];
          dR.col(j) = lag_r[j + 1] - lag_r[j];
        }
        const Eigen::VectorXd gamma = dR.colPivHouseholderQr().solve(r);
        if (gamma.allFinite()) next -= (dX + dR) * gamma;
      }
      for (Eigen::Index k = 0; k < next.size(); ++k) next[k] = std::max(next[k], 0.0);  // F_n >= 0
      model_.set_lagged_normal_forces(next);
    }
    rec.friction_iterations = fi;
    rec.friction_settled = settled;
    if (!settled && !at_floor)
      return fail("the friction lag did not settle in " + std::to_string(options_.friction_iterations) +
                  " solves (solver.friction_iterations)");
    if (model_.contacts_stale(s)) {
      if (pass >= 10) return fail("the neighbour list kept changing within the increment");
      model_.find_contacts(s);
      model_.lag_normal_forces(s);
      ++rec.rebuilds;
      continue;
    }
    break;
  }
  // An unstable equilibrium (a saddle past a limit point, or a symmetric state whose unstable
  // mode has zero gradient) satisfies the residual test: leave it along the direction of
  // negative curvature and minimise again.
  bool marginal = false;  // no lower energy along the negative curvature
  for (int kick = 0; last.stability == Stability::Unstable && kick < 3; ++kick) {
    const std::vector<Vec3> x_kick = s.x;
    const std::vector<Quat> q_kick = s.q;
    const SolveResult before_kick = last;
    if (!descend_negative_curvature()) {
      marginal = true;
      break;
    }
    // The descent to the next stable equilibrium is an energy minimisation (KINSOL's line
    // search on |F| need not descend); KINSOL then polishes the minimiser's result.
    last = descent_.solve(problem_);
    ++rec.solves;
    rec.iterations += last.iterations;
    rec.linear_solves += last.linear_solves;
    rec.shifts += last.shifts;
    if (last.left_region) return jump_fail();
    if (last.converged && nonlinear_ == QuasiStaticOptions::Nonlinear::Kinsol) {
      last = solve_once();
      ++rec.solves;
      rec.iterations += last.iterations;
      rec.linear_solves += last.linear_solves;
    }
    if (!last.converged) {
      // A descent that does not end within max_iterations (the energy falls ever more slowly
      // along a slide at the Coulomb cap) leaves the equilibrium it started from marginal:
      // accepted, flagged. A jump past a limit point is found by the jump test below and
      // relaxed at the floor by relax_snap(). (Descents of 20 x max_iterations, retried smaller
      // on failure, released B at the first snap of the frictional pair test: 6.9 N, not 14.7.)
      s.x = x_kick;
      s.q = q_kick;
      last = before_kick;
      marginal = true;
      break;
    }
  }
  // No lower energy along the negative curvature (a marginal, rounding-level instability: a
  // nearly free body, or every contact of a body sliding at the Coulomb cap, where the lagged
  // potential is flat along the slide): accepted at any size with the flag kept in the record.
  // A saddle left three times without reaching a stable state is retried smaller.
  if (last.stability == Stability::Unstable && !marginal && !at_floor)
    return fail("the equilibrium reached is unstable (" + last.diagnosis + ")");

  const double motion = free_motion(x0);
  const double e_end = model_.energy(s);
  update_reactions();
  double work = 0;
  for (std::size_t k = 0; k < groups_.size(); ++k)
    work += 0.5 * (r_start[k] + reaction(groups_[k].name)).dot(du * groups_[k].rate);
  const bool jump = motion > bound;
  const std::vector<ContactState> st = states_now();
  if (jump && jump_fails) return jump_fail();
  // The incremental friction potential takes each contact's tangential path in an increment
  // as a straight segment: a loaded contact may slide at most max_slip length scales in one
  // (above the floor), or its path is not resolved (increments of 0.1 l: 14.39 N against 14.70).
  const double slide = friction ? model_.largest_slide(s) : 0.0;
  if (slide > options_.max_slip * scales_.length && !at_floor) {
    Attempt a = fail("a loaded contact slid " + num(slide / scales_.length) + " length scales (solver.max_slip = " +
                     num(options_.max_slip) + ")");
    a.slide = slide;
    return a;
  }
  if (dry_run) {
    const double force = load_force();
    Attempt a = fail("");
    a.ok = true;
    a.load_force = force;
    return a;
  }
  rec.increment = du;
  rec.energy = e_end;
  rec.residual = last.scaled_residual;
  rec.stability = last.stability;
  rec.max_motion = motion;
  rec.max_slide = slide;
  rec.snap = jump;
  rec.energy_released = work - (e_end - e_start);
  rec.stick = rec.slip = 0;
  for (ContactState c : st) {
    rec.stick += c == ContactState::Stick;
    rec.slip += c == ContactState::Slip;
  }
  if (jump || !(du > 0)) {
    secant_x_.clear();
    secant_w_.clear();
  } else {
    secant_x_.resize(s.size());
    secant_w_.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      secant_x_[i] = (s.x[i] - x0[i]) / du;
      secant_w_[i] = log_map(QuatT<double>::from(s.q[i] * q0[i].conjugate())) / du;
    }
  }
  model_.commit_increment(s);
  Attempt ok;
  ok.ok = true;
  return ok;
}

void QuasiStaticSolver::relax_snap(double du, IncrementRecord& rec, bool end_when_stalled) {
  Spheres& s = system_.spheres;
  for (const DrivenGroup& g : groups_)
    for (int i : g.spheres) s.x[i] += du * g.rate;
  const Eigen::VectorXd fscale = problem_.dof_force_scales();
  Eigen::VectorXd g;
  const double cap = options_.snap_step * scales_.length;  // arc length of a step [m]
  const bool friction = model_.has_friction();
  double step_length = cap;
  int balanced_kicks = 0;  // kicks along negative curvature since the state was last out of balance
  auto centre_force = [&]() {  // largest net force component on a free sphere centre [N]
    problem_.gradient(g);
    double f = 0;
    for (Eigen::Index i = 0; i < g.size(); ++i)
      if (fscale[i] == scales_.force) f = std::max(f, std::abs(g[i]));
    return f;
  };
  bool stalled = false;  // the last step ended balanced before its commit
  for (int step = 0; step < options_.snap_steps; ++step) {
    if (model_.update_contacts(s)) ++rec.rebuilds;
    model_.lag_normal_forces(s);
    const double force = centre_force();
    if (stalled || !(force > options_.tolerance * scales_.force)) {
      // Balanced: an end only if stable; from the saddle next to the limit point, go on
      // downhill along the negative curvature. Three kicks without the state moving off again
      // (a step that ends unbalanced) are a marginal instability (as in an increment): the end.
      stalled = false;
      if (check_stability(problem_, stability_cholesky_, newton_.options().stability_shift, nullptr) ==
              Stability::Stable ||
          ++balanced_kicks > 3 || !descend_negative_curvature())
        return;
      continue;
    }
    // A step whose minimisation fails, or moves a sphere by more than twice its length (the
    // negative curvature of the snap beats k_p: the minimiser of the step runs off to a far
    // state and the path is no longer the overdamped one), is retried from its start with half
    // the length.
    const std::vector<Vec3> x_step = s.x;
    const std::vector<Quat> q_step = s.q;
    SolveResult r;
    int tries = 0;
    for (;; ++tries) {
      proximal_.set_stiffness(force / step_length);
      proximal_.set_anchor();
      {
        const MotionBoundScope bound_scope{problem_};
        problem_.set_motion_bound(x_step, 2 * std::min(step_length, cap));
        r = newton_.solve(proximal_);
      }
      ++rec.solves;
      rec.iterations += r.iterations;
      rec.linear_solves += r.linear_solves;
      rec.shifts += r.shifts;
      if (r.converged) break;
      s.x = x_step;
      s.q = q_step;
      step_length *= 0.5;
      if (tries >= 10)
        throw InvariantError("relaxation step " + std::to_string(step + 1) + " did not converge (" + r.reason +
                             "); " + contact_diagnosis(r.diagnosis));
    }
    // A length that had to be halved is kept for the next step (doubled, it would only fail again).
    // With friction, a step that moved less than a tenth of its length (held by the stiffness,
    // not by k_p) lets the next one grow past snap_step: k_p then falls away and the step
    // becomes a Newton step. A contact that carries its Coulomb cap creeps otherwise: each
    // commit leaves its spring short of the load by up to smoothing/4 of the cap, each step
    // slides it by about the band and ends with k_p times that slide unbalanced, and the
    // relaxation never ends (mu = 1: 3000 steps at 4.5e-3 N). The motion bound stays at
    // twice the capped length, and the length at kStiffGrowth times the cap (the retries that
    // halve it must come back under the cap).
    const bool stiff = friction && free_motion(x_step) < 0.1 * step_length;
    if (tries == 0) step_length = std::min(2 * step_length, stiff ? kStiffGrowth * cap : cap);
    // Balanced at the step's own anchors: the motion has stopped. The commit may still leave a
    // net force of up to smoothing/4 of a sliding contact's cap (its spring shortened to the
    // elastic part) that would drive a creep of ever smaller steps; the increment of size 0
    // that ends the relaxation balances it.
    const bool balanced_at_anchors = !(centre_force() > options_.tolerance * scales_.force);
    stalled = end_when_stalled && balanced_at_anchors;
    if (!balanced_at_anchors) balanced_kicks = 0;
    model_.commit_increment(s);
  }
  throw InvariantError("no equilibrium within " + std::to_string(options_.snap_steps) + " relaxation steps");
}

bool QuasiStaticSolver::descend_negative_curvature() {
  // Inverse iteration with the shifted exact Hessian, (H + tau M) v_{k+1} = M v_k: converges to
  // the eigenvector of the smallest eigenvalue of M^-1 H (tau from shift-and-retry makes the
  // matrix definite just above -lambda_min).
  Eigen::SparseMatrix<double> H;
  problem_.exact_hessian(H);
  const Eigen::VectorXd m = diagonal_scale(problem_, H);
  SparseCholesky chol;
  if (!chol.factorize(H, &m, 0.0)) return false;
  Eigen::VectorXd v = Eigen::VectorXd::Ones(H.rows());
  for (Eigen::Index i = 0; i < v.size(); ++i) v[i] = std::sin(1.0 + 0.7 * double(i));  // deterministic start
  for (int it = 0; it < 30; ++it) {
    v = chol.solve(m.cwiseProduct(v));
    const double norm = std::sqrt(v.dot(m.cwiseProduct(v)));
    if (!(norm > 0) || !std::isfinite(norm)) return false;
    v /= norm;
  }
  if (!(v.dot(H * v) < 0)) return false;
  // Scale to at most 0.05 length scales (0.05 rad), and take the sign and size that lower the energy.
  const double vmax = scaled_max_norm(v, problem_.dof_length_scales());
  v *= 0.05 / vmax;
  const double e0 = problem_.energy();
  problem_.save();
  for (double a = 1; a >= 1.0 / 64; a *= 0.5)
    for (double sign : {1.0, -1.0}) {
      problem_.apply_step(sign * a * v);
      if (problem_.energy() < e0) return true;
      problem_.restore();
    }
  return false;
}

std::string QuasiStaticSolver::floor_failure(double du, const std::string& why) const {
  return "quasi-static increment " + std::to_string(last_.index + 1) + " from load " + num(load_ / options_.load_scale) +
         " l failed at the smallest increment " + num(du / options_.load_scale) + " l (solver.min_increment): " + why;
}

const IncrementRecord& QuasiStaticSolver::advance() {
  const double t0 = now_seconds();
  IncrementRecord rec;
  rec.attempts = 0;
  const double slide_limit = options_.max_slip * scales_.length;  // [m]
  while (true) {
    const double du = std::min({std::max(du_, min_increment_), max_increment_, increment_cap_});
    Attempt other;  // cross-check: the other solver on the same increment from the same start
    if (options_.cross_check) {
      nonlinear_ = options_.nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? QuasiStaticOptions::Nonlinear::Newton
                                                                               : QuasiStaticOptions::Nonlinear::Kinsol;
      IncrementRecord ignored;
      other = try_increment(du, ignored, false, true);
      nonlinear_ = options_.nonlinear;
    }
    IncrementRecord trial;
    Attempt a = try_increment(du, trial, false);
    if (options_.cross_check && a.ok && !trial.snap) {
      if (other.ok) {
        trial.cross_checked = true;
        trial.cross_check_force = other.load_force;
      } else {
        trial.cross_check_missed = true;
      }
    }
    ++rec.attempts;
    if ((a.jump || !a.ok) && at_increment_floor(du)) {
      // A limit point located to the floor (the minimiser jumped, or found no equilibrium
      // near): relax along the snap, then converge its end.
      const Spheres& s = system_.spheres;
      const std::vector<Vec3> x_start = s.x;
      const double e_start = model_.energy(s);
      std::vector<Vec3> r_start;
      for (const DrivenGroup& g : groups_) r_start.push_back(reaction(g.name));
      const std::string why = a.why;
      IncrementRecord relax;
      try {
        // An end that does not converge (the neighbour list keeps changing, or no convergence)
        // is relaxed on until balanced after the commits too, and converged again.
        relax_snap(du, relax, true);
        a = try_increment(0.0, trial, true);
        if (!a.ok) {
          relax_snap(0.0, relax, false);
          a = try_increment(0.0, trial, true);
        }
        if (!a.ok) throw InvariantError("the end of the relaxation did not converge: " + a.why);
      } catch (const InvariantError& e) {
        throw InvariantError(floor_failure(du, why) + "; relaxed as a snap: " + e.what());
      }
      double work = 0;
      for (std::size_t k = 0; k < groups_.size(); ++k)
        work += 0.5 * (r_start[k] + reaction(groups_[k].name)).dot(du * groups_[k].rate);
      const double motion = free_motion(x_start);
      trial.energy = model_.energy(s);
      trial.energy_released = work - (trial.energy - e_start);
      trial.max_motion = motion;
      trial.increment = du;
      // A relaxation that ends within the jump bound reached the increment's own equilibrium
      // (the minimiser only overshot on its way there): no snap.
      trial.snap = motion > jump_bound(du);
      trial.iterations += relax.iterations;
      trial.linear_solves += relax.linear_solves;
      trial.shifts += relax.shifts;
      trial.solves += relax.solves;
      trial.rebuilds += relax.rebuilds;
    }
    if (a.ok) {
      trial.attempts = rec.attempts;
      rec = trial;
      load_ += du;
      rec.load = load_;
      rec.index = last_.index + 1;
      const bool easy = !rec.snap && rec.friction_iterations <= 3 &&
                        rec.iterations <= options_.easy_iterations * std::max(1, rec.solves);
      if (easy) du_ = std::min(du * options_.growth, max_increment_);
      else du_ = du;
      // The next increment is sized to slide at most 0.9 max_slip (the slide scales with it).
      if (rec.max_slide > 0) du_ = std::min(du_, std::max(du * 0.9 * slide_limit / rec.max_slide, min_increment_));
      if (rec.snap || load_ >= jump_load_) jump_load_ = HUGE_VAL;
      else if (std::isfinite(jump_load_)) du_ = std::min(du_, std::max(0.5 * (jump_load_ - load_), min_increment_));
      break;
    }
    if (a.jump) jump_load_ = load_ + du;
    last_failure_ = a.why;
    if (at_increment_floor(du))
      throw InvariantError(floor_failure(du, a.why));
    du_ = std::max(a.slide > 0 ? std::min(0.5, 0.9 * slide_limit / a.slide) * du : 0.5 * du, min_increment_);
  }
  rec.wall_seconds = now_seconds() - t0;
  total_iterations_ += rec.iterations;
  last_ = rec;
  return last_;
}

}  // namespace tangle
