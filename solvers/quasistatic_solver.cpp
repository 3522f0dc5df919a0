#include "solvers/quasistatic_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/stop_request.hpp"

namespace tangle {
namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

DofMask make_mask(const System& system, const std::vector<DrivenGroup>& groups) {
  DofMask mask(system.spheres.size());
  for (const DrivenGroup& g : groups)
    for (int i : g.spheres) mask.fix_sphere(i);
  return mask;
}

void add_counts(SolveResult& total, const SolveResult& r) {
  total.iterations += r.iterations;
  total.chord_steps += r.chord_steps;
  total.linear_solves += r.linear_solves;
  total.shifts += r.shifts;
  total.function_evaluations += r.function_evaluations;
  total.steepest_descent_steps += r.steepest_descent_steps;
}

}  // namespace

NewtonOptions newton_options(const QuasiStaticOptions& o) {
  NewtonOptions n;
  n.rtol = o.tolerance;
  n.max_iterations = o.max_iterations;
  // Residual test only: a free particle barely touching has near-floppy modes along which the
  // Newton decrement stays large while the forces are at rounding level; the stability check
  // guards against stopping off a minimum.
  n.decrement_tolerance = std::numeric_limits<double>::infinity();
  n.max_step = o.max_step;
  n.check_stability = false;  // of the proximal problem: the increment checks the model's own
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

namespace {

constexpr double kStiffGrowth = 256;  ///< largest relaxation step length with friction, over snap_step

NewtonOptions descent_options(const QuasiStaticOptions& o) {
  NewtonOptions n = newton_options(o);
  n.check_stability = true;  // it minimises the model's problem itself
  return n;
}

NewtonOptions relaxation_options(const QuasiStaticOptions& o) {
  NewtonOptions n = newton_options(o);
  // One relaxation step's problem differs little from the last one's.
  n.reuse_factorization = true;
  return n;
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
    p.push_back({"solver.min_increment", number_text(min_increment), "must not exceed solver.increment = " + number_text(increment), "-"});
  if (!(max_increment >= increment))
    p.push_back({"solver.max_increment", number_text(max_increment), "must not be below solver.increment = " + number_text(increment), "-"});
  using schema::closed;
  using schema::open;
  auto internal = [&](const char* name, double value, std::optional<schema::Bound> min,
                      std::optional<schema::Bound> max = std::nullopt) {
    check_internal_option("quasi-static", name, value, min, max, p);
  };
  internal("load_scale", load_scale, open(0));
  internal("growth", growth, closed(1));
  internal("easy_iterations", easy_iterations, closed(1));
  internal("stall_iterations", stall_iterations, closed(1));
  internal("max_step", max_step, open(0));
  internal("jump_factor", jump_factor, open(1));
  internal("kinsol_regularization", kinsol_regularization, closed(0));
  internal("proximal_stiffness", proximal_stiffness, closed(0));
  internal("proximal_iterations", proximal_iterations, closed(1));
  internal("snap_step", snap_step, open(0));
  internal("snap_steps", snap_steps, closed(1));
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
                                     const QuasiStaticOptions& options, ProblemScales scales,
                                     std::vector<DrivenBoundary> boundaries)
    : system_(system),
      model_(model),
      groups_((options.validate(), std::move(groups))),
      boundaries_(std::move(boundaries)),
      options_(options),
      nonlinear_(options.nonlinear),
      scales_(scales),
      mask_(make_mask(system, groups_)),
      problem_(system, model, mask_, scales),
      proximal_(problem_, options.proximal_stiffness * scales.force / scales.length),
      newton_(newton_options(options)),
      descent_(descent_options(options)),
      relaxation_(relaxation_options(options)),
      kinsol_(kinsol_options(options)),
      du_(options.increment * options.load_scale),
      min_increment_(options.min_increment * options.load_scale),
      max_increment_(options.max_increment * options.load_scale) {
  TANGLE_CHECK(scales.force > 0 && scales.length > 0, "problem scales must be positive");
  prescribed_.assign(system_.spheres.size(), 0);
  for (const DrivenGroup& g : groups_) {
    drive_rates_.push_back(g.rate);
    for (int i : g.spheres) prescribed_[i] = 1;
  }
  const BoundaryTerm* boundary_term = model_.boundary_contacts();
  for (const DrivenBoundary& b : boundaries_) {
    TANGLE_CHECK(boundary_term && b.index < boundary_term->boundaries().size(),
                 "driven boundary '" + b.name + "' is not in the model");
    drive_rates_.push_back(b.rate);
  }
  for (const Vec3& rate : drive_rates_) max_rate_ = std::max(max_rate_, rate.norm());
  model_.set_friction_smoothing(options_.friction_smoothing);
  if ((model_.has_contact() || model_.has_boundaries()) && max_rate_ > 0) increment_cap_ = model_.skin() / max_rate_;
  restart();
}

void QuasiStaticSolver::restart() {
  model_.check_state(system_.spheres);
  model_.find_contacts(system_.spheres);
  model_.begin_increment(system_.spheres);
  model_.lag_normal_forces(system_.spheres);
  load_ = 0;
  jump_load_ = HUGE_VAL;
  secant_x_.clear();
  secant_w_.clear();
  update_reactions();
}

void QuasiStaticSolver::drive(double du) {
  Spheres& s = system_.spheres;
  for (const DrivenGroup& g : groups_)
    for (int i : g.spheres) s.x[i] += du * g.rate;
  for (const DrivenBoundary& b : boundaries_) model_.boundary_contacts()->boundaries()[b.index]->translate(du * b.rate);
}

void QuasiStaticSolver::update_reactions() {
  gradient_ = problem_.full_gradient();
  forces_.assign(system_.spheres.size(), Vec3::Zero());
  for (std::size_t i = 0; i < forces_.size(); ++i) forces_[i] = -gradient_.segment<3>(kDofsPerSphere * i);
  boundary_reactions_.clear();
  for (const DrivenBoundary& b : boundaries_)
    boundary_reactions_.push_back(
        model_.boundary_contacts()->reaction(system_.spheres, model_.increment_start(), b.index));
}

double QuasiStaticSolver::load_force() const {
  const std::vector<Vec3> r = drive_reactions();
  double p = 0;
  for (std::size_t k = 0; k < r.size(); ++k) p += r[k].dot(drive_rates_[k]);
  return p;
}

Vec3 QuasiStaticSolver::reaction(const std::string& name) const {
  for (const DrivenGroup& g : groups_)
    if (g.name == name) {
      Vec3 r = Vec3::Zero();
      for (int i : g.spheres) r += gradient_.segment<3>(kDofsPerSphere * i);
      return r;
    }
  for (std::size_t k = 0; k < boundaries_.size(); ++k)
    if (boundaries_[k].name == name) return boundary_reactions_[k];
  throw InvariantError("no driven group or boundary named '" + name + "'");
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
      r = kinsol_.solve(proximal_, iteration_limit_);
      if (!r.converged || !(proximal_.energy() <= e_start + 1e-12 * std::abs(e_start))) {
        // KINSOL's line search on |F| stalls where a barely touching body moves along a soft mode
        // into contacts whose force grows as delta^3/2 (or it ends above the step's starting
        // energy: a root that is no minimiser of the step): the Newton minimiser takes the step
        // from the same start, and KINSOL must then converge from its result.
        add_counts(total, r);
        proximal_.restore();
        const SolveResult m = newton_.solve(proximal_, iteration_limit_, stall_window_);
        add_counts(total, m);
        ++kinsol_fallbacks_;
        if (m.converged) r = kinsol_.solve(proximal_, iteration_limit_);
        else r = m;
      }
    } else {
      r = newton_.solve(proximal_, iteration_limit_, stall_window_);
    }
    add_counts(total, r);
    problem_.gradient(g);
    r.residual = g.size() ? g.cwiseAbs().maxCoeff() : 0.0;
    r.scaled_residual = scaled_max_norm(g, fscale);
    r.energy = problem_.energy();
    r.iterations = total.iterations;
    r.chord_steps = total.chord_steps;
    r.linear_solves = total.linear_solves;
    r.shifts = total.shifts;
    r.function_evaluations = total.function_evaluations;
    r.steepest_descent_steps = total.steepest_descent_steps;
    if (!r.converged) return r;
    if (r.scaled_residual <= options_.tolerance) return r;
    if (k >= options_.proximal_iterations) {
      r.converged = false;
      r.reason = "the proximal iteration did not reach the tolerance in " + std::to_string(k) +
                 " steps (scaled residual " + number_text(r.scaled_residual) + ")";
      r.diagnosis = "residual dominated by " + dominant_dofs(problem_, g, fscale);
      return r;
    }
  }
}

void QuasiStaticSolver::assess_stability(SolveResult& r) {
  std::string diagnosis;
  r.stability = check_stability(problem_, stability_cholesky_, newton_.options().stability_shift, &diagnosis);
  r.diagnosis = r.stability == Stability::Unstable ? diagnosis : std::string();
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
           number_text(loaded[j].first / scales_.length) + " d, F_n " + number_text(contacts->history().fn[loaded[j].second]) + " N";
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

std::vector<Vec3> QuasiStaticSolver::drive_reactions() const {
  std::vector<Vec3> r;
  for (const DrivenGroup& g : groups_) r.push_back(reaction(g.name));
  r.insert(r.end(), boundary_reactions_.begin(), boundary_reactions_.end());
  return r;
}

double QuasiStaticSolver::drive_work(const std::vector<Vec3>& start, double du) const {
  const std::vector<Vec3> end = drive_reactions();
  double work = 0;
  for (std::size_t k = 0; k < end.size(); ++k) work += 0.5 * (start[k] + end[k]).dot(du * drive_rates_[k]);
  return work;
}

double QuasiStaticSolver::jump_bound(double du) const {
  // A force at the residual tolerance moves a free body by up to tolerance F / k_p in one
  // proximal step: motion within that is no jump.
  const double k_p = options_.proximal_stiffness * scales_.force / scales_.length;
  const double noise = std::max(1e-3 * scales_.length, k_p > 0 ? options_.tolerance * scales_.force / k_p : 0.0);
  return options_.jump_factor * max_rate_ * du + noise;
}

void QuasiStaticSolver::relax_snap(double du, IncrementRecord& rec, bool end_when_stalled) {
  // From the increment start the drive is applied and the state relaxes at fixed drive along
  // the overdamped path, in proximal steps of about snap_step length scales for the fastest
  // sphere, each lagged and committed like an increment, until the net forces meet the
  // tolerance at a stable state (docs/design.md §6.5).
  Spheres& s = system_.spheres;
  drive(du);
  relaxation_.forget_factorization();  // a relaxation depends on its own start alone
  const Eigen::VectorXd fscale = problem_.dof_force_scales();
  Eigen::VectorXd g;
  const double cap = options_.snap_step * scales_.length;  // arc length of a step [m]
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
    throw_if_stop_requested("in relaxation step " + std::to_string(step + 1) + " of a snap");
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
    relaxation_step(step, force, cap, step_length, rec);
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

void QuasiStaticSolver::relaxation_step(int step, double force, double cap, double& step_length,
                                        IncrementRecord& rec) {
  // A step whose minimisation fails, or moves a sphere by more than twice its length (the
  // negative curvature of the snap beats k_p: the minimiser of the step runs off to a far state
  // and the path is no longer the overdamped one), is retried from its start with half the length.
  Spheres& s = system_.spheres;
  const std::vector<Vec3> x_step = s.x;
  const std::vector<Quat> q_step = s.q;
  int tries = 0;
  for (;; ++tries) {
    proximal_.set_stiffness(force / step_length);
    proximal_.set_anchor();
    SolveResult r;
    {
      const MotionBoundScope bound_scope{problem_};
      problem_.set_motion_bound(x_step, 2 * std::min(step_length, cap));
      r = relaxation_.solve(proximal_);
    }
    rec.add(r);
    if (r.converged) break;
    s.x = x_step;
    s.q = q_step;
    step_length *= 0.5;
    if (tries >= 10)
      throw InvariantError("relaxation step " + std::to_string(step + 1) + " did not converge (" + r.reason + "); " +
                           contact_diagnosis(r.diagnosis));
  }
  // A length that had to be halved is kept for the next step (doubled, it would only fail
  // again). With friction, a step that moved less than a tenth of its length (held by the
  // stiffness, not by k_p) lets the next one grow past snap_step, up to kStiffGrowth times it:
  // k_p then falls away and the step becomes a Newton step, so that a contact carrying its
  // Coulomb cap, which each commit leaves a little short of its load, is found balanced instead
  // of creeping. The motion bound stays at twice the capped length.
  const bool stiff = model_.has_friction() && free_motion(x_step) < 0.1 * step_length;
  if (tries == 0) step_length = std::min(2 * step_length, stiff ? kStiffGrowth * cap : cap);
}

bool QuasiStaticSolver::descend_negative_curvature() {
  // Inverse iteration with the shifted exact Hessian, (H + tau M) v_{k+1} = M v_k: converges to
  // the eigenvector of the smallest eigenvalue of M^-1 H (tau from shift-and-retry makes the
  // matrix definite just above -lambda_min).
  Eigen::SparseMatrix<double> H;
  problem_.exact_hessian(H);
  const Eigen::VectorXd m = diagonal_scale(problem_, H);
  // The stability check's factorisation: the same exact Hessian, so its analysis stands.
  SparseCholesky& chol = stability_cholesky_;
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
  return "quasi-static increment " + std::to_string(last_.index + 1) + " from load " + number_text(load_ / options_.load_scale) +
         " l failed at the smallest increment " + number_text(du / options_.load_scale) + " l (solver.min_increment): " + why;
}

void QuasiStaticSolver::snap_at_floor(double du, const std::string& why, IncrementRecord& trial) {
  // A limit point located to the floor (the minimiser jumped, or found no equilibrium near):
  // relax along the snap, then converge its end. An end that does not converge (the contacts
  // keep changing, or no convergence) is relaxed on until balanced after the commits too, and
  // converged again.
  const Spheres& s = system_.spheres;
  const std::vector<Vec3> x_start = s.x;
  const double e_start = model_.energy(s);
  const std::vector<Vec3> r_start = drive_reactions();
  IncrementRecord relax;
  try {
    relax_snap(du, relax, true);
    Attempt a = try_increment(0.0, trial, true);
    if (!a.ok) {
      relax_snap(0.0, relax, false);
      a = try_increment(0.0, trial, true);
    }
    if (!a.ok) throw InvariantError("the end of the relaxation did not converge: " + a.why);
  } catch (const InvariantError& e) {
    throw InvariantError(floor_failure(du, why) + "; relaxed as a snap: " + e.what());
  }
  const double motion = free_motion(x_start);
  trial.energy = model_.energy(s);
  trial.energy_released = drive_work(r_start, du) - (trial.energy - e_start);
  trial.max_motion = motion;
  trial.increment = du;
  // A relaxation that ends within the jump bound reached the increment's own equilibrium (the
  // minimiser only overshot on its way there): no snap.
  trial.snap = motion > jump_bound(du);
  trial.add(relax);
}

void QuasiStaticSolver::next_increment_after(const IncrementRecord& rec, double du) {
  const int fresh_iterations = rec.iterations - rec.chord_steps;
  const bool easy = !rec.snap && rec.friction_iterations <= 3 &&
                    fresh_iterations <= options_.easy_iterations * std::max(1, rec.solves);
  du_ = easy ? std::min(du * options_.growth, max_increment_) : du;
  // The next increment is sized to slide at most 0.9 max_slip (the slide scales with it).
  const double slide_limit = options_.max_slip * scales_.length;  // [m]
  if (rec.max_slide > 0) du_ = std::min(du_, std::max(du * 0.9 * slide_limit / rec.max_slide, min_increment_));
  // After a jump at load lambda_j the limit point is bracketed: until the snap is accepted (or
  // the load reaches lambda_j), an increment covers at most half the distance to lambda_j.
  if (rec.snap || load_ >= jump_load_)
    jump_load_ = HUGE_VAL;
  else if (std::isfinite(jump_load_))
    du_ = std::min(du_, std::max(0.5 * (jump_load_ - load_), min_increment_));
}

const IncrementRecord& QuasiStaticSolver::equilibrate() {
  const double t0 = now_seconds();
  IncrementRecord rec;
  const Attempt a = try_increment(0.0, rec, true);
  if (!a.ok) snap_at_floor(0.0, a.why, rec);
  rec.load = load_;
  rec.index = last_.index;
  rec.wall_seconds = now_seconds() - t0;
  last_ = rec;
  return last_;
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
      snap_at_floor(du, a.why, trial);
      a.ok = true;
    }
    if (a.ok) {
      trial.attempts = rec.attempts;
      trial.retries = rec.retries;
      trial.retry_iterations = rec.retry_iterations;
      rec = trial;
      load_ += du;
      rec.load = load_;
      rec.index = last_.index + 1;
      next_increment_after(rec, du);
      break;
    }
    ++rec.retries[static_cast<std::size_t>(a.cause)];
    rec.retry_iterations += trial.iterations;
    if (a.jump) jump_load_ = load_ + du;
    du_ = std::max(a.slide > 0 ? std::min(0.5, 0.9 * slide_limit / a.slide) * du : 0.5 * du, min_increment_);
  }
  rec.wall_seconds = now_seconds() - t0;
  last_ = rec;
  summary_.add(rec, load_force());
  summary_.kinsol_fallbacks = kinsol_fallbacks_;
  return last_;
}

// ---- records ----------------------------------------------------------------------------------

void IncrementRecord::add(const SolveResult& r) {
  ++solves;
  iterations += r.iterations;
  chord_steps += r.chord_steps;
  linear_solves += r.linear_solves;
  shifts += r.shifts;
}

void IncrementRecord::add(const IncrementRecord& part) {
  iterations += part.iterations;
  chord_steps += part.chord_steps;
  linear_solves += part.linear_solves;
  shifts += part.shifts;
  solves += part.solves;
  rebuilds += part.rebuilds;
}

const char* retry_name(Retry cause) {
  switch (cause) {
    case Retry::NoConvergence: return "no_convergence";
    case Retry::FrictionLag: return "friction_lag";
    case Retry::Jump: return "jump";
    case Retry::Slide: return "slide";
    case Retry::Unstable: return "unstable";
    case Retry::NeighbourList: return "neighbour_list";
  }
  return "unknown";
}

void QuasiStaticSummary::add(const IncrementRecord& r, double force) {
  ++increments;
  iterations += r.iterations;
  for (std::size_t k = 0; k < kRetryCauses; ++k) retries[k] += r.retries[k];
  retry_iterations += r.retry_iterations;
  solves += r.solves;
  snaps += r.snap;
  unsettled += !r.friction_settled;
  unstable += r.stability == Stability::Unstable;
  if (r.cross_checked) {
    ++cross_checked;
    const double gap = std::abs(r.cross_check_force - force);
    cross_check_gap = std::max(cross_check_gap, gap);
    if (r.stability == Stability::Stable) cross_check_stable_gap = std::max(cross_check_stable_gap, gap);
  }
  cross_check_misses += r.cross_check_missed;
  if (force > peak_force) {  // the other solver's force at the peak increment
    peak_force = force;
    peak_cross_checked = r.cross_checked;
    cross_check_strength = r.cross_checked ? r.cross_check_force : 0.0;
  }
}

std::vector<std::pair<std::string, double>> QuasiStaticSummary::columns(bool cross_check) const {
  const double n = std::max(1.0, double(increments));
  std::vector<std::pair<std::string, double>> c = {
      {"increments", double(increments)}, {"iterations", double(iterations)},
      {"iterations_per_increment", iterations / n}, {"solves", double(solves)},
      {"limit_point_snaps", double(snaps)}, {"unsettled_friction_increments", double(unsettled)},
      {"unstable_increments", double(unstable)}, {"kinsol_fallbacks", double(kinsol_fallbacks)},
      {"retry_iterations", double(retry_iterations)}};
  for (std::size_t k = 0; k < kRetryCauses; ++k)
    c.emplace_back(std::string("retries_") + retry_name(static_cast<Retry>(k)), double(retries[k]));
  if (cross_check)
    c.insert(c.end(), {{"cross_checked_increments", double(cross_checked)},
                       {"cross_check_misses", double(cross_check_misses)},
                       {"cross_check_peak_compared", peak_cross_checked ? 1.0 : 0.0},
                       {"cross_check_strength_N", cross_check_strength},
                       {"cross_check_max_gap_N", cross_check_gap},
                       {"cross_check_max_gap_stable_N", cross_check_stable_gap}});
  return c;
}

std::string QuasiStaticSummary::brief_report(bool kinsol, bool cross_check) const {
  std::string text = std::to_string(increments) + " increments (" + std::to_string(snaps) + " limit-point snaps, " +
                     std::to_string(unsettled) + " with an unsettled friction lag), " + std::to_string(iterations) +
                     " iterations (" + format("%.3g", iterations / std::max(1.0, double(increments))) +
                     " per increment), " + std::to_string(solves) + " solves";
  long refused = 0;
  std::string causes;
  for (std::size_t k = 0; k < kRetryCauses; ++k)
    if (retries[k] > 0) {
      refused += retries[k];
      std::string name = retry_name(static_cast<Retry>(k));
      std::replace(name.begin(), name.end(), '_', ' ');
      causes += (causes.empty() ? "" : ", ") + std::to_string(retries[k]) + " " + name;
    }
  if (refused > 0)
    text += "; " + std::to_string(refused) + " tries refused and retried smaller (" + causes + "), " +
            std::to_string(retry_iterations) + " iterations more";
  if (kinsol)
    text += " (" + std::to_string(kinsol_fallbacks) + " proximal steps where KINSOL stalled taken by the Newton minimiser)";
  if (cross_check)
    text += std::string("; cross-check: ") + (kinsol ? "newton" : "kinsol") +
            " on the same increments from the same starts " +
            (peak_cross_checked ? "gives " + format("%.8g", cross_check_strength) + " N at the peak increment; "
                                : std::string("found no equilibrium at the peak increment; ")) +
            std::to_string(cross_checked) + " compared, largest gap of the force conjugate to the load " +
            format("%.3g", cross_check_gap) + " N (" + format("%.3g", cross_check_stable_gap) +
            " N at stable equilibria), " + std::to_string(cross_check_misses) + " where it found no equilibrium";
  return text;
}

}  // namespace tangle
