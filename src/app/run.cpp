#include "src/app/run.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "src/app/run_setup.hpp"
#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/plot.hpp"

namespace tangle {

RunSetup::RunSetup(const SceneSpec& s, const std::string& dir)
    : scene(s), out_dir((ensure_directory(dir), dir)), log(dir + "/run.log"), wall_start(wall_seconds()) {
  log.info("tangle " TANGLE_VERSION ": scene '" + scene.name + "' from " + scene.source);
  write_file_atomically(path("scene.resolved.toml"), scene.resolved_toml);
  built = build_scene(scene);
  const System& sys = built.system;
  log.info("built " + std::to_string(sys.particles.size()) + " particles, " + std::to_string(sys.spheres.size()) +
           " spheres, " + std::to_string(sys.bonds.size()) + " bonds, " + std::to_string(sys.exclusions.size()) +
           " same-particle contact exclusions");
  if (scene.solver.mass_scale != 1) {
    scale_masses(built.system.spheres, scene.solver.mass_scale);
    log.info("mass scaling: every mass and inertia x " + std::to_string(scene.solver.mass_scale));
  }
  model = std::make_unique<Model>(built.system, scene);
  std::string terms;
  for (const std::string& t : model->term_names()) terms += (terms.empty() ? "" : ", ") + t;
  log.info("assembled terms: " + (terms.empty() ? std::string("none") : terms) +
           (model->has_damping() ? " (+ normal contact damping)" : ""));

  if (scene.solver.kind == SolverSpec::Kind::Quasistatic) {
    TANGLE_CHECK(scene.pair_test.has_value(), "the quasi-static path needs a protocol");
    const double l = scene.shapes.at(scene.pair_test->shape).crown;
    // Load parameter: the clamp separation u; a moving group's rate is its share of it.
    std::vector<DrivenGroup> groups;
    for (const GroupSpec& g : scene.groups)
      groups.push_back({g.name, built.groups.at(g.name),
                        g.motion == GroupSpec::Motion::Velocity ? Vec3(g.velocity / (2 * scene.pair_test->pull_speed))
                                                                : Vec3::Zero()});
    QuasiStaticOptions options;
    options.nonlinear = scene.solver.nonlinear == SolverSpec::Nonlinear::Kinsol ? QuasiStaticOptions::Nonlinear::Kinsol
                                                                                 : QuasiStaticOptions::Nonlinear::Newton;
    options.increment = scene.solver.increment * l;
    options.min_increment = scene.solver.min_increment * l;
    options.max_increment = scene.solver.max_increment * l;
    options.tolerance = scene.solver.tolerance;
    options.max_iterations = scene.solver.max_iterations;
    options.friction_iterations = scene.solver.friction_iterations;
    options.friction_tolerance = scene.solver.friction_tolerance;
    options.friction_smoothing = scene.solver.friction_smoothing;
    options.predictor = scene.solver.predictor;
    options.cross_check = scene.solver.cross_check;
    options.max_slip = scene.solver.max_slip;
    options.skin = scene.solver.skin;
    const ProblemScales scales = default_scales(built.system, *model);
    quasistatic = std::make_unique<QuasiStaticSolver>(built.system, *model, std::move(groups), options, scales);
    char line[240];
    std::snprintf(line, sizeof line,
                  "quasi-static path (%s): %d free dofs, increments u/l %.3g (%.3g..%.3g), tolerance %.3g of "
                  "F = %.4g N, L = %.4g m, skin %.3g m",
                  options.nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? "kinsol" : "newton",
                  quasistatic->mask().free_count(), scene.solver.increment, scene.solver.min_increment,
                  scene.solver.max_increment, options.tolerance, scales.force, scales.length,
                  quasistatic->neighbours().skin());
    log.info(line);
    if (quasistatic->increment_cap() < options.max_increment)
      log.info("increments capped at u/l = " + std::to_string(quasistatic->increment_cap() / l) +
               " (solver.max_increment = " + std::to_string(scene.solver.max_increment) +
               "): a clamp moves at most the neighbour skin per increment, so no contact is stepped over");
    return;
  }
  std::vector<PrescribedGroup> groups;
  for (const GroupSpec& g : scene.groups)
    groups.push_back({g.name, built.groups.at(g.name),
                      g.motion == GroupSpec::Motion::Velocity ? g.velocity : Vec3::Zero(), g.ramp_time});
  ExplicitOptions options;
  options.time_step = scene.solver.time_step;
  options.safety = scene.solver.safety;
  options.local_damping = scene.solver.local_damping;
  options.skin = scene.solver.skin;
  solver = std::make_unique<ExplicitSolver>(built.system, *model, std::move(groups), options);
  char line[160];
  std::snprintf(line, sizeof line, "explicit path: dt = %.4g s (stable estimate %.4g s), skin %.3g m, local damping %.3g",
                solver->time_step(), solver->stable_estimate(), solver->neighbours().skin(), scene.solver.local_damping);
  log.info(line);
}

void RunSetup::check_health(const std::string& where, double overlap) const {
  model->check_state(built.system.spheres);
  double d_min = HUGE_VAL;
  for (double r : built.system.spheres.radius) d_min = std::min(d_min, 2 * r);
  if (overlap > scene.solver.max_overlap * d_min) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "contact overlap %.3g m = %.3g d exceeds solver.max_overlap = %g d", overlap,
                  overlap / d_min, scene.solver.max_overlap);
    throw InvariantError(std::string(buf) + " at " + where +
                         ": the contact is too soft for this force (raise contact.normal_stiffness)" +
                         (solver ? ", or the time step too large" : ""));
  }
}

void RunSetup::plot(const std::string& csv, const std::string& png, const std::string& x, const std::string& y,
                    const std::string& title, const std::string& x_label, const std::string& y_label) {
  if (!scene.output.plots) return;
  PlotRequest request{path(csv), path(png), x, {y}, title, x_label, y_label, false};
  const std::string problem = draw_plot(request);
  if (problem.empty())
    log.info("plot: " + path(png));
  else
    log.warn("plot " + png + " not drawn: " + problem);
}

int run_job(const SceneSpec& scene, const std::string& out_dir) {
  if (!scene.pair_test && !(scene.solver.duration > 0))
    throw InputError(scene.source + ": key 'solver.duration' = " + std::to_string(scene.solver.duration) +
                     ": a scene without a protocol ([pair_test]) needs a simulated time > 0 [s]");
  if (scene.solver.kind == SolverSpec::Kind::Quasistatic && !scene.pair_test)
    throw InputError(scene.source + ": key 'solver.kind' = \"quasistatic\": the quasi-static path runs a protocol "
                     "([pair_test])");
  RunSetup run(scene, out_dir);
  return scene.pair_test ? run_pair_test(run) : run_dynamics(run);
}

}  // namespace tangle
