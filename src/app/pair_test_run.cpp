// The pair-strength protocol on the explicit path: pull the clamps of A and C apart at
// constant speed, record F(u), stop when B is released (or at the largest extension).
#include <cmath>
#include <cstdio>

#include "src/analysis/force_curve.hpp"
#include "src/app/run_setup.hpp"
#include "src/core/errors.hpp"
#include "src/io/csv.hpp"
#include "src/io/vtk.hpp"

namespace tangle {
namespace {

/// Total normal force [N] of the contacts between particle `b` and any other particle.
double contact_force_on(const System& sys, const PairList& pairs, const ContactHistory& h, int b) {
  double total = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int pa = sys.spheres.particle[pairs[k].first], pb = sys.spheres.particle[pairs[k].second];
    if ((pa == b) != (pb == b)) total += h.fn[k];
  }
  return total;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

int run_pair_test(RunSetup& run) {
  const SceneSpec& scene = run.scene;
  const PairTestSpec& p = *scene.pair_test;
  const ShapeSpec& shape = scene.shapes.at(p.shape);
  const double l = shape.crown, E = scene.materials.at(shape.material).young_modulus;
  const double force_unit = E * l * l;
  ExplicitSolver& solver = *run.solver;
  System& sys = run.built.system;
  const int particle_B = 1;

  CsvTable series(run.path("pair_force.csv"),
                  {"u_m", "u_over_l", "force_N", "force_over_El2", "contact_force_B_N", "kinetic_energy_J", "time_s"});
  VtkSeries snapshots(run.out_dir, "pair");
  const double separation_rate = 2 * p.pull_speed;
  const double u_end = p.max_extension * l, u_sample = p.sample_extension * l;
  const double u_snapshot = scene.output.snapshots > 0 ? u_end / scene.output.snapshots : HUGE_VAL;
  const long steps_per_sample = std::max(1L, std::lround(u_sample / (separation_rate * solver.time_step())));
  run.log.info("pair test: theta = " + fmt("%g", shape.theta_deg) + " deg, mu = " + fmt("%g", scene.contact.friction) +
               ", pull speed " + fmt("%g", p.pull_speed) + " m/s per clamp, " + std::to_string(steps_per_sample) +
               " steps per sample, up to u/l = " + fmt("%g", p.max_extension));

  std::vector<double> us, forces;
  double force_max = 0, u_at_max = 0, u_last_contact = 0, next_snapshot = 0;
  bool released = false;
  Progress progress(run.log, "pair test", u_end);
  auto record = [&](double u) {
    const double force = 0.5 * (solver.reaction("clamp_C").x() - solver.reaction("clamp_A").x());
    const double fb = contact_force_on(sys, solver.neighbours().pairs(), solver.history(), particle_B);
    series.add_row({u, u / l, force, force / force_unit, fb, solver.kinetic_energy(), solver.time()});
    us.push_back(u);
    forces.push_back(force);
    if (force > force_max) {
      force_max = force;
      u_at_max = u;
    }
    if (fb > 0) u_last_contact = u;
    if (scene.output.vtk && u >= next_snapshot) {
      snapshots.add(solver.time(), sys, solver.forces());
      next_snapshot += u_snapshot;
    }
  };

  try {
    record(0);
    while (true) {
      for (long k = 0; k < steps_per_sample; ++k) solver.step();
      const double u = solver.group("clamp_C").displacement_at(solver.time()).x() -
                       solver.group("clamp_A").displacement_at(solver.time()).x();
      run.check_health("u/l = " + fmt("%.4g", u / l) + " (F = " + fmt("%.4g", forces.back()) + " N)");
      record(u);
      progress.update(u, "F = " + fmt("%.4g", forces.back()) + " N");
      if (us.size() % 50 == 0) series.flush();
      if (force_max > 0 && u > u_at_max && u - u_last_contact > p.release_extension * l) {
        released = true;
        break;
      }
      if (u >= u_end) break;
    }
  } catch (...) {
    series.flush();
    run.log.info("stopped: the force series up to the failure is in " + series.path());
    throw;
  }
  series.flush();
  if (scene.output.vtk) snapshots.add(solver.time(), sys, solver.forces());

  const CurveSummary curve = summarize_curve(us, forces);
  const double wall = wall_seconds() - run.wall_start;
  CsvTable summary(run.path("pair_summary.csv"),
                   {"theta_deg", "mu", "pull_speed_m_s", "mass_scale", "strength_N", "strength_over_El2", "u_at_peak_m",
                    "u_at_peak_over_l", "first_snap_force_N", "first_snap_u_over_l", "snaps", "released", "steps",
                    "time_step_s", "wall_time_s"});
  const bool snapped = !curve.snaps.empty();
  summary.add_row({shape.theta_deg, scene.contact.friction, p.pull_speed, scene.solver.mass_scale, curve.force_max,
                   curve.force_max / force_unit, curve.u_max, curve.u_max / l,
                   snapped ? curve.snaps.front().force_peak : curve.force_max,
                   (snapped ? curve.snaps.front().u_peak : curve.u_max) / l, double(curve.snaps.size()),
                   released ? 1.0 : 0.0, double(solver.steps()), solver.time_step(), wall});
  summary.flush();
  run.plot("pair_force.csv", "pair_force.png", "u_over_l", "force_over_El2",
           "Pair strength, theta = " + fmt("%g", shape.theta_deg) + " deg, mu = " + fmt("%g", scene.contact.friction),
           "u / l", "F / (E l^2)");

  run.log.info("pair strength " + fmt("%.5g", curve.force_max) + " N (F/(E l^2) = " +
               fmt("%.4e", curve.force_max / force_unit) + ") at u/l = " + fmt("%.4g", curve.u_max / l));
  if (snapped)
    run.log.info("first snap at u/l = " + fmt("%.4g", curve.snaps.front().u_peak / l) + ", F = " +
                 fmt("%.5g", curve.snaps.front().force_peak) + " N; " + std::to_string(curve.snaps.size()) + " snaps");
  run.log.info(released ? "B released at u/l = " + fmt("%.4g", us.back() / l)
                        : "stopped at the largest extension u/l = " + fmt("%.4g", us.back() / l) + " (B not released)");
  run.log.info(std::to_string(solver.steps()) + " steps in " + format_duration(wall) + "; outputs in " + run.out_dir);
  return 0;
}

}  // namespace tangle
