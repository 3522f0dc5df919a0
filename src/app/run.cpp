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

void RunSetup::check_health(const std::string& where) const {
  model->check_state(built.system.spheres);
  double d_min = HUGE_VAL;
  for (double r : built.system.spheres.radius) d_min = std::min(d_min, 2 * r);
  const double overlap = solver->last_stats().max_overlap;
  if (overlap > scene.solver.max_overlap * d_min) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "contact overlap %.3g m = %.3g d exceeds solver.max_overlap = %g d", overlap,
                  overlap / d_min, scene.solver.max_overlap);
    throw InvariantError(std::string(buf) + " at " + where +
                         ": the contact is too soft for this force (raise contact.normal_stiffness), "
                         "or the time step too large");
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
  RunSetup run(scene, out_dir);
  return scene.pair_test ? run_pair_test(run) : run_dynamics(run);
}

}  // namespace tangle
