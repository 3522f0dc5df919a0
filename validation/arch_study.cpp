#include "validation/arch_study.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "models/model.hpp"
#include "src/build/builder.hpp"
#include "src/io/csv.hpp"
#include "models/model_spec.hpp"
#include "protocols/scene.hpp"
#include "src/scene/scene_loader.hpp"

namespace tangle::validation {

ArchOptions fixed_increment_arch(double increment_over_h) {
  ArchOptions o;
  o.increment = o.min_increment = o.max_increment = increment_over_h;
  return o;
}

ArchResult run_arch(const ArchOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  const double a = o.half_span, h = o.rise, d = o.diameter;
  std::ostringstream toml;
  toml.precision(17);
  toml << "[scene]\nname = \"von-mises-truss\"\n"
       << "[materials.steel]\nyoung_modulus = " << o.young_modulus << "\npoisson_ratio = 0.3\ndensity = 7850.0\n"
       << "[shapes.truss]\nkind = \"polyline\"\npoints = [[" << -a << ", 0.0, 0.0], [0.0, 0.0, " << h << "], [" << a
       << ", 0.0, 0.0]]\nsphere_diameter = " << d << "\nspacing = " << d << "\nsection = \"circle\"\nwire_diameter = " << d
       << "\n[[particles]]\nname = \"truss\"\nshape = \"truss\"\n"
       << "[[groups]]\nname = \"left\"\nbox_min = [" << -2 * a << ", -1.0, -1.0]\nbox_max = [" << -a + 0.25 * d
       << ", 1.0, 1.0]\n"
       << "[[groups]]\nname = \"right\"\nbox_min = [" << a - 0.25 * d << ", -1.0, -1.0]\nbox_max = [" << 2 * a
       << ", 1.0, 1.0]\n"
       << "[[groups]]\nname = \"apex\"\nbox_min = [" << -0.25 * d << ", -1.0, -1.0]\nbox_max = [" << 0.25 * d
       << ", 1.0, 1.0]\n"
       << "[contact]\nself_contact = false\nfriction = 0.0\n";
  const SceneSpec scene = parse_scene_text(toml.str(), "<von Mises truss>", scene_schema());
  BuiltScene built = build_scene(scene);
  Model model(built.system, model_spec(scene));
  std::vector<DrivenGroup> groups = {{"left", built.groups.at("left"), Vec3::Zero()},
                                     {"right", built.groups.at("right"), Vec3::Zero()},
                                     {"apex", built.groups.at("apex"), Vec3(0, 0, -1)}};
  QuasiStaticOptions qo;
  qo.nonlinear = o.nonlinear;
  qo.increment = o.increment * h;
  qo.min_increment = o.min_increment * h;
  qo.max_increment = o.max_increment * h;
  qo.tolerance = o.tolerance;
  qo.jump_factor = 1e6;  // displacement control of the apex: no jump is expected
  QuasiStaticSolver solver(built.system, model, groups, qo, default_scales(built.system, model));

  ArchResult r;
  auto record = [&](double energy) {
    // Force the drive applies to the apex, downwards positive.
    const double f = -solver.reaction("apex").z();
    r.w.push_back(solver.load());
    r.force.push_back(f);
    r.energy.push_back(energy);
  };
  record(model.energy(built.system.spheres));
  while (solver.load() < o.end_deflection * h * (1 - 1e-12)) {
    const IncrementRecord& inc = solver.advance();
    r.all_stable = r.all_stable && inc.stability == Stability::Stable;
    r.iterations += inc.iterations;
    record(inc.energy);
  }
  r.increments = solver.increments();
  // The limit point: the first local maximum of F(w).
  std::size_t k = 0;
  while (k + 1 < r.force.size() && r.force[k + 1] >= r.force[k]) ++k;
  r.limit_load = r.force[k];
  r.w_at_limit = r.w[k];
  if (k > 0 && k + 1 < r.force.size()) {
    // Parabola through (w_{k-1}, F_{k-1}), (w_k, F_k), (w_{k+1}, F_{k+1}): its maximum.
    const double x0 = r.w[k - 1], x1 = r.w[k], x2 = r.w[k + 1];
    const double y0 = r.force[k - 1], y1 = r.force[k], y2 = r.force[k + 1];
    const double d01 = (y1 - y0) / (x1 - x0), d12 = (y2 - y1) / (x2 - x1), c = (d12 - d01) / (x2 - x0);
    if (c < 0) {
      const double b = d01 - c * (x0 + x1);
      const double xm = -b / (2 * c);
      if (xm > x0 && xm < x2) {
        r.w_at_limit = xm;
        r.limit_load = y0 + (xm - x0) * (d01 + c * (xm - x1));
      }
    }
  }
  r.min_force = r.limit_load;
  for (std::size_t i = k; i < r.force.size(); ++i) r.min_force = std::min(r.min_force, r.force[i]);
  r.final_force = r.force.back();
  r.final_w = r.w.back();
  double work = 0;
  for (std::size_t i = 1; i < r.w.size(); ++i) work += 0.5 * (r.force[i] + r.force[i - 1]) * (r.w[i] - r.w[i - 1]);
  double f_max = 0;
  for (double f : r.force) f_max = std::max(f_max, std::abs(f));
  r.work_error = std::abs(work - (r.energy.back() - r.energy.front())) / (f_max * r.final_w);
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

void write_arch_csv(const ArchResult& r, const ArchOptions& o, const std::string& path) {
  CsvTable t(path, {"w_m", "w_over_h", "force_N", "energy_J"});
  for (std::size_t i = 0; i < r.w.size(); ++i) t.add_row({r.w[i], r.w[i] / o.rise, r.force[i], r.energy[i]});
  t.flush();
}

}  // namespace tangle::validation
