// One quasi-static increment as named steps (docs/design.md §6.2): the start saved, the
// prediction, the friction-lag fixed point with the contact search, the way out of saddles, the
// acceptance tests and the record and commit.
#include <cmath>

#include <Eigen/QR>

#include "models/rotation.hpp"
#include "solvers/quasistatic_solver.hpp"
#include "src/core/text.hpp"
#include "src/io/stop_request.hpp"

namespace tangle {
namespace {

/// Anderson acceleration of a fixed point x <- Phi(x) over the last `depth` iterates: the next
/// iterate combines them so that the residual Phi(x) - x of the linearised map vanishes (a secant
/// method on the fixed point).
class AndersonMixer {
 public:
  explicit AndersonMixer(std::size_t depth) : depth_(depth) {}
  /// The next iterate after x, whose residual is r = Phi(x) - x.
  Eigen::VectorXd next(const Eigen::VectorXd& x, const Eigen::VectorXd& r) {
    xs_.push_back(x);
    rs_.push_back(r);
    if (xs_.size() > depth_) {
      xs_.erase(xs_.begin());
      rs_.erase(rs_.begin());
    }
    const int m = int(xs_.size()) - 1;
    Eigen::VectorXd next = x + r;
    if (m > 0) {
      Eigen::MatrixXd dX(x.size(), m), dR(x.size(), m);
      for (int j = 0; j < m; ++j) {
        dX.col(j) = xs_[j + 1] - xs_[j];
        dR.col(j) = rs_[j + 1] - rs_[j];
      }
      const Eigen::VectorXd gamma = dR.colPivHouseholderQr().solve(r);
      if (gamma.allFinite()) next -= (dX + dR) * gamma;
    }
    return next;
  }

 private:
  std::size_t depth_;
  std::vector<Eigen::VectorXd> xs_, rs_;
};

/// Lagged normal forces of the mixer's iterates kept: a few, as the lag's gain changes from
/// one solve to the next.
constexpr std::size_t kLagDepth = 4;

}  // namespace

QuasiStaticSolver::Start QuasiStaticSolver::take_start() const {
  const Spheres& s = system_.spheres;
  std::vector<Vec3> positions;
  for (const DrivenBoundary& b : boundaries_) positions.push_back(model_.boundary_contacts()->boundaries()[b.index]->position());
  return {s.x, s.q, model_.save(), gradient_, forces_, model_.energy(s), drive_reactions(), positions};
}

void QuasiStaticSolver::roll_back(const Start& start) {
  Spheres& s = system_.spheres;
  s.x = start.x;
  s.q = start.q;
  for (std::size_t k = 0; k < boundaries_.size(); ++k)
    model_.boundary_contacts()->boundaries()[boundaries_[k].index]->set_position(start.boundary_positions[k]);
  model_.restore(start.model);
  gradient_ = start.gradient;
  forces_ = start.forces;
}

QuasiStaticSolver::Attempt QuasiStaticSolver::try_increment(double du, IncrementRecord& rec, bool accept_jump,
                                                            bool dry_run) {
  Spheres& s = system_.spheres;
  const Start start = take_start();
  auto fail = [&](const std::string& why, Retry cause) {
    roll_back(start);
    Attempt a;
    a.why = why;
    a.cause = cause;
    return a;
  };
  const bool friction = model_.has_friction();
  const bool at_floor = at_increment_floor(du);
  const double bound = jump_bound(du);
  const bool jump_fails = !at_floor || !accept_jump;
  // Above the floor a slow solve gives up after half the iterations, or once it stalls: the
  // increment is retried at half the size, which costs less than iterating on where Newton
  // converges slowly. A dry run (the cross-check's other solver) is not retried, so it keeps
  // them all.
  iteration_limit_ = at_floor || dry_run ? options_.max_iterations : std::max(1, options_.max_iterations / 2);
  stall_window_ = at_floor || dry_run ? 0 : options_.stall_iterations;
  auto jump_fail = [&]() {
    Attempt a = fail("jump past a limit point (a free sphere moved " + number_text(free_motion(start.x) / scales_.length) +
                     " length scales): locating it",
                     Retry::Jump);
    a.jump = true;
    return a;
  };
  // Without friction, where a jump fails the attempt, a minimiser (or a descent from a saddle)
  // that moves a sphere beyond the bound stops there instead of descending to the far
  // equilibrium only to be refused. With friction a Newton path along a slide at the cap can
  // leave the bound and come back near the start: its jumps are found at the end only.
  const MotionBoundScope bound_scope{problem_};
  if (jump_fails && !friction) problem_.set_motion_bound(start.x, bound);

  const Spheres predicted = predict(du, bound);
  if (model_.update_contacts(s)) ++rec.rebuilds;
  // The first solve's lag is the normal forces of the predicted state, whichever start the
  // minimisation takes: a contact closing in the increment has its friction from the first
  // solve (from F_n = 0 a body held by friction alone could slide out of the cone in it, and
  // the lag's fixed point stay on the root F_n = 0).
  model_.lag_normal_forces(predicted);
  LagOutcome lag = settle_lag(rec, at_floor);
  if (lag.jumped) return jump_fail();
  if (!lag.failure.empty()) return fail(lag.failure, lag.cause);
  SolveResult& last = lag.last;
  bool marginal = false;
  if (!leave_saddles(last, rec, marginal)) return jump_fail();
  // A saddle left three times without reaching a stable state is retried smaller; a marginal one
  // (no lower energy along the negative curvature) is accepted with the flag in the record.
  if (last.stability == Stability::Unstable && !marginal && !at_floor)
    return fail("the equilibrium reached is unstable (" + last.diagnosis + ")", Retry::Unstable);

  update_reactions();
  const bool jump = free_motion(start.x) > bound;
  if (jump && jump_fails) return jump_fail();
  // The incremental friction potential takes each contact's path in an increment as a straight
  // segment: a loaded contact may slide at most max_slip length scales in one (above the floor).
  const double slide = friction ? model_.largest_slide(s) : 0.0;
  if (slide > options_.max_slip * scales_.length && !at_floor) {
    Attempt a = fail("a loaded contact slid " + number_text(slide / scales_.length) + " length scales (solver.max_slip = " +
                     number_text(options_.max_slip) + ")",
                     Retry::Slide);
    a.slide = slide;
    return a;
  }
  if (dry_run) {
    const double force = load_force();
    roll_back(start);
    Attempt a;
    a.ok = true;
    a.load_force = force;
    return a;
  }
  record(du, start, last, slide, jump, rec);
  Attempt ok;
  ok.ok = true;
  return ok;
}

Spheres QuasiStaticSolver::predict(double du, double bound) {
  Spheres& s = system_.spheres;
  drive(du);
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
  // The minimisation starts there when that lowers the incremental energy. Only the start
  // changes, not the equilibrium sought (the motion is measured from the increment start).
  if (options_.predictor && secant_motion > 0 && secant_motion < 0.1 * bound &&
      model_.energy(predicted) < model_.energy(s)) {
    s.x = predicted.x;
    s.q = predicted.q;
  }
  return predicted;
}

QuasiStaticSolver::LagOutcome QuasiStaticSolver::settle_lag(IncrementRecord& rec, bool at_floor) {
  Spheres& s = system_.spheres;
  const bool friction = model_.has_friction();
  LagOutcome out;
  Eigen::VectorXd solved_lag;  // the lag of the last solve, whose stability the increment takes
  for (int pass = 0;; ++pass) {
    int solves = 0;
    bool settled = false;
    AndersonMixer mixer(kLagDepth);
    while (solves < options_.friction_iterations) {
      throw_if_stop_requested("in a solve of an increment");
      ++solves;
      out.last = solve_once();
      rec.add(out.last);
      if (out.last.left_region) {
        out.jumped = true;
        return out;
      }
      if (!out.last.converged || !std::isfinite(out.last.energy) || !std::isfinite(out.last.residual)) {
        out.failure = "no convergence (" + out.last.reason + "); " + contact_diagnosis(out.last.diagnosis);
        out.cause = Retry::NoConvergence;
        return out;
      }
      if (!friction) {
        settled = true;
        break;
      }
      const Eigen::VectorXd f = model_.lagged_normal_forces();
      solved_lag = f;
      model_.lag_normal_forces(s);
      const Eigen::VectorXd r = model_.lagged_normal_forces() - f;
      // Settled when the friction force the lag moves, mu |dF_n|, is negligible: a contact
      // sitting on the Coulomb cap may flip stick/slip with no change of force.
      const double change = r.size() ? r.cwiseAbs().maxCoeff() : 0.0;
      if (model_.friction_law().mu * change <= options_.friction_tolerance * scales_.force) {
        settled = true;
        break;
      }
      // Near a frictional limit the plain fixed point F_n <- F_n(solution) has a gain of
      // magnitude 1 or more (a body whose contacts all slip follows the friction forces, which
      // follow F_n): the next lag is Anderson-accelerated, F_n >= 0.
      Eigen::VectorXd next = mixer.next(f, r);
      for (Eigen::Index k = 0; k < next.size(); ++k) next[k] = std::max(next[k], 0.0);
      model_.set_lagged_normal_forces(next);
    }
    rec.friction_iterations = solves;
    rec.friction_settled = settled;
    if (!settled && !at_floor) {
      out.cause = Retry::FrictionLag;
      out.failure = "the friction lag did not settle in " + std::to_string(options_.friction_iterations) +
                    " solves (solver.friction_iterations)";
      return out;
    }
    if (!model_.contacts_stale(s)) {
      // The stability of the last solve, under the lag it was solved with.
      if (!friction) {
        assess_stability(out.last);
        return out;
      }
      const Eigen::VectorXd next_lag = model_.lagged_normal_forces();
      model_.set_lagged_normal_forces(solved_lag);
      assess_stability(out.last);
      model_.set_lagged_normal_forces(next_lag);
      return out;
    }
    if (pass >= 10) {
      out.failure = "the neighbour list kept changing within the increment";
      out.cause = Retry::NeighbourList;
      return out;
    }
    model_.find_contacts(s);
    model_.lag_normal_forces(s);
    ++rec.rebuilds;
  }
}

bool QuasiStaticSolver::leave_saddles(SolveResult& last, IncrementRecord& rec, bool& marginal) {
  // An unstable equilibrium (a saddle past a limit point, or a symmetric state whose unstable
  // mode has zero gradient) satisfies the residual test: leave it along the direction of
  // negative curvature and minimise again.
  Spheres& s = system_.spheres;
  marginal = false;
  for (int kick = 0; last.stability == Stability::Unstable && kick < 3; ++kick) {
    const std::vector<Vec3> x_kick = s.x;
    const std::vector<Quat> q_kick = s.q;
    const SolveResult before_kick = last;
    if (!descend_negative_curvature()) {
      marginal = true;  // no lower energy along the negative curvature
      return true;
    }
    // The descent to the next stable equilibrium is an energy minimisation (KINSOL's line
    // search on |F| need not descend); KINSOL then polishes the minimiser's result.
    last = descent_.solve(problem_);
    rec.add(last);
    if (last.left_region) return false;
    if (last.converged && nonlinear_ == QuasiStaticOptions::Nonlinear::Kinsol) {
      last = solve_once();
      if (last.converged) assess_stability(last);
      rec.add(last);
    }
    if (!last.converged) {
      // A descent that does not end within max_iterations (the energy falls ever more slowly
      // along a slide at the Coulomb cap) leaves the equilibrium it started from marginal. A
      // jump past a limit point is found by the jump test and relaxed at the floor.
      s.x = x_kick;
      s.q = q_kick;
      last = before_kick;
      marginal = true;
      return true;
    }
  }
  return true;
}

void QuasiStaticSolver::record(double du, const Start& start, const SolveResult& last, double slide, bool snap,
                               IncrementRecord& rec) {
  Spheres& s = system_.spheres;
  const double e_end = model_.energy(s);
  rec.increment = du;
  rec.energy = e_end;
  rec.residual = last.scaled_residual;
  rec.stability = last.stability;
  rec.max_motion = free_motion(start.x);
  rec.max_slide = slide;
  rec.snap = snap;
  rec.energy_released = drive_work(start.reactions, du) - (e_end - start.energy);
  rec.stick = rec.slip = 0;
  for (ContactState c : states_now()) {
    rec.stick += c == ContactState::Stick;
    rec.slip += c == ContactState::Slip;
  }
  if (snap || !(du > 0)) {
    secant_x_.clear();
    secant_w_.clear();
  } else {
    secant_x_.resize(s.size());
    secant_w_.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i) {
      secant_x_[i] = (s.x[i] - start.x[i]) / du;
      secant_w_[i] = log_map(QuatT<double>::from(s.q[i] * start.q[i].conjugate())) / du;
    }
  }
  model_.commit_increment(s);
}

}  // namespace tangle
