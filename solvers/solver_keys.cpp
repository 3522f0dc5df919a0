#include "solvers/solver_keys.hpp"

#include "src/core/errors.hpp"
#include "src/core/text.hpp"

namespace tangle {
namespace {

const schema::Schema& solver_schema() {
  static const schema::Schema s = [] {
    schema::Schema m;
    add_solver_keys(m);
    return m;
  }();
  return s;
}

}  // namespace

void add_solver_keys(schema::Schema& s) {
  using namespace schema;
  const std::vector<std::string> qs = {"quasistatic"};
  s.add({"solver", Layout::Table, true, "The solution path and its settings."});
  s.add({
      enm("solver", "kind", {"explicit", "quasistatic"}, "\"explicit\"",
          "Solution path: explicit (velocity-Verlet DEM) or quasistatic (load increments, each an energy "
          "minimisation; needs a protocol with a load parameter, such as [pair_test])."),
      bounded(flt("solver", "time_step", "0.0", "s", "Time step; 0 = safety times the stable estimate."), closed(0)),
      bounded(flt("solver", "safety", "0.5", "-", "Fraction of the stable time step used when time_step = 0."), open(0),
              closed(1)),
      bounded(flt("solver", "mass_scale", "1.0", "-", "Density scaling: every mass and inertia times this."), open(0)),
      bounded(flt("solver", "local_damping", "0.0", "-", "Cundall local damping coefficient alpha."), closed(0), open(1)),
      bounded(flt("solver", "skin", "0.0", "m", "Neighbour-list skin; 0 = a quarter of the smallest sphere diameter."),
              closed(0)),
      bounded(flt("solver", "max_steps", "1e9", "-",
                  "Most explicit time steps (or quasi-static increments at the smallest size) a run may need to "
                  "reach its protocol's end; a scene needing more is refused before any work, naming the keys that "
                  "set its length."),
              closed(1)),
      bounded(of_type(Type::Int, "solver", "max_spheres", "2000000", "",
                      "Most spheres a scene may build (about 1 kB of memory each); a scene needing more is refused "
                      "before anything is built, naming the shape's spacing."),
              closed(1)),
      bounded(flt("solver", "max_overlap", "0.5", "-",
                  "A run stops with a diagnosis when a contact overlap exceeds this fraction of the sphere diameter "
                  "(at d/2 a leg can pass through a chain of spheres)."),
              open(0)),
      when(enm("solver", "nonlinear", {"newton", "kinsol"}, "\"newton\"",
               "Nonlinear solver of each increment: newton (energy minimisation, CHOLMOD) or kinsol (SUNDIALS KINSOL "
               "with KLU on the same residual and Jacobian)."),
           "kind", qs),
      when(bounded(flt("solver", "increment", "1e-3", "-",
                       "First load increment, over the protocol's length l (the pair test: the change of the clamp "
                       "separation u per increment, over the crown l)."),
                   open(0)),
           "kind", qs),
      when(bounded(flt("solver", "min_increment", "1e-6", "-",
                       "Smallest increment, over l: a limit point is located to it; an increment that fails at this "
                       "size stops the run with a diagnosis. At most solver.increment."),
                   open(0)),
           "kind", qs),
      when(bounded(flt("solver", "max_increment", "2e-3", "-",
                       "Largest increment, over l (the size grows x1.5 after an easy increment). At least "
                       "solver.increment."),
                   open(0)),
           "kind", qs),
      when(bounded(flt("solver", "tolerance", "1e-6", "-",
                       "Residual tolerance of each solve: the largest force (moment) over K_n d (K_n d^2)."),
                   open(0), open(1)),
           "kind", qs),
      when(bounded(of_type(Type::Int, "solver", "max_iterations", "50", "",
                           "Nonlinear iterations of each solve. Above the increment floor a solve gives up after half "
                           "as many and the increment is retried at half the size, which costs less than iterating on "
                           "where Newton converges slowly."),
                   closed(1)),
           "kind", qs),
      when(bounded(of_type(Type::Int, "solver", "friction_iterations", "10", "",
                           "Solves of the friction-lag fixed point of an increment: the lagged normal forces must "
                           "settle within them, or the increment is retried at half the size (at the floor it is "
                           "accepted, flagged)."),
                   closed(1)),
           "kind", qs),
      when(bounded(flt("solver", "friction_tolerance", "1e-6", "-",
                       "The friction lag has settled when the friction force it changes, mu times the largest change "
                       "of a lagged normal force, is at most this times K_n d."),
                   open(0), open(1)),
           "kind", qs),
      when(bounded(flt("solver", "friction_smoothing", "0.01", "-",
                       "Half-width of the band around the Coulomb cap, over the cap's spring length mu F_n / k_t, over "
                       "which the incremental friction potential turns from sticking to sliding with a continuous "
                       "Hessian (0: the Huber potential itself); the lag settles in a few solves instead of cycling "
                       "at the cap, at a bias of the strength the validation report measures."),
                   closed(0), open(1)),
           "kind", qs),
      when(bounded(flt("solver", "max_slip", "0.1", "-",
                       "Largest tangential displacement of a loaded frictional contact in one increment, over the "
                       "sphere diameter d: a larger one is retried smaller and the next increment is sized to it (the "
                       "incremental friction potential takes each contact's path in an increment as a straight "
                       "segment)."),
                   open(0)),
           "kind", qs),
      when(of_type(Type::Bool, "solver", "predictor", "true", "",
                   "Start each increment's minimisation from the last smooth increment's secant (first-order "
                   "continuation) where that moves no sphere by more than a tenth of the jump test's bound and "
                   "lowers the energy; false: from the last equilibrium. The equilibria sought are the same."),
           "kind", qs),
      when(of_type(Type::Bool, "solver", "cross_check", "false", "",
                   "Verification: before each increment the other nonlinear solver (kinsol for newton, newton for "
                   "kinsol) solves the same increment from the same start and is rolled back; its force conjugate to "
                   "the load is written per increment (cross_check_force_N in increments.csv), the strength it gives "
                   "and the largest gap in the summary. About doubles the run time; the path is the chosen "
                   "solver's."),
           "kind", qs),
      bounded(flt("solver", "duration", "0.0", "s", "Simulated time of a scene without a protocol (required > 0 there)."),
              closed(0)),
  });
}

const schema::Key& solver_key(const std::string& name) { return solver_schema().key("solver", name); }

std::string OptionProblem::text() const {
  return (scene_key ? "key '" + key + "'" : key) + " = " + value + ": " + what + (unit.empty() ? "" : " [" + unit + "]");
}

void check_solver_option(const std::string& name, double value, std::vector<OptionProblem>& problems) {
  const schema::Key& k = solver_key(name);
  const std::string what = k.bound_problem(value);
  if (!what.empty()) problems.push_back({k.pattern(), number_text(value), what, k.unit});
}

void check_internal_option(const std::string& owner, const std::string& name, double value,
                           std::optional<schema::Bound> min, std::optional<schema::Bound> max,
                           std::vector<OptionProblem>& problems) {
  const std::string what = schema::bounded(schema::flt(owner, name, "0", "", ""), min, max).bound_problem(value);
  if (!what.empty()) problems.push_back({owner + " option " + name, number_text(value), what, "", false});
}

void throw_option_problems(const std::vector<OptionProblem>& problems) {
  if (problems.empty()) return;
  std::string msg;
  for (const OptionProblem& p : problems) msg += (msg.empty() ? "" : "\n") + p.text();
  throw InputError(msg);
}

}  // namespace tangle
