#include "validation/arch_study.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "models/model.hpp"
#include "src/build/builder.hpp"
#include "src/core/errors.hpp"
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
  const double box = 0.25 * std::min(o.spacing, d);  // half-width of the group boxes: one sphere each
  std::ostringstream toml;
  toml.precision(17);
  toml << "[scene]\nname = \"von-mises-truss\"\n"
       << "[materials.steel]\nyoung_modulus = " << o.young_modulus << "\npoisson_ratio = " << o.poisson_ratio
       << "\ndensity = 7850.0\n"
       << "[shapes.truss]\nkind = \"polyline\"\npoints = [[" << -a << ", 0.0, 0.0], [0.0, 0.0, " << h << "], [" << a
       << ", 0.0, 0.0]]\nsphere_diameter = " << d << "\nspacing = " << o.spacing << "\nsection = \"circle\"\nwire_diameter = " << d
       << "\n[[particles]]\nname = \"truss\"\nshape = \"truss\"\n"
       << "[[groups]]\nname = \"left\"\nbox_min = [" << -2 * a << ", -1.0, -1.0]\nbox_max = [" << -a + box
       << ", 1.0, 1.0]\n"
       << "[[groups]]\nname = \"right\"\nbox_min = [" << a - box << ", -1.0, -1.0]\nbox_max = [" << 2 * a
       << ", 1.0, 1.0]\n"
       << "[[groups]]\nname = \"apex\"\nbox_min = [" << -box << ", -1.0, -1.0]\nbox_max = [" << box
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

namespace {

/// One member of the continuum truss, from the support (-a, 0) to the apex (0, h) in the (x, z)
/// plane, s its arc length in the stress-free state.
struct ElasticaMember {
  double a = 0, h = 0, EA = 0, GA = 0, EI = 0;
  bool pinned = false;
  int steps = 1000;  ///< RK4 steps along the member
  double length() const { return std::hypot(a, h); }
  double angle() const { return std::atan2(h, a); }

  /// Position (x, z), section angle phi and moment m at the apex end, from the end force
  /// n = (u0, u1) (exerted by the apex on the member, constant along it) and u2: the moment at
  /// the support (clamped) or the section angle there (pinned, where the moment is zero).
  Eigen::Vector4d shoot(const Eigen::Vector3d& u) const {
    const double nx = u[0], nz = u[1], ds = length() / steps;
    Eigen::Vector4d y(-a, 0, pinned ? u[2] : angle(), pinned ? 0 : u[2]);
    // Reissner beam: r' = (1 + N / EA) t + (Q / GA) t_perp, phi' = m / EI, m' = -(r' x n).
    const auto rate = [&](const Eigen::Vector4d& z) {
      const double c = std::cos(z[2]), s = std::sin(z[2]);
      const double stretch = 1 + (nx * c + nz * s) / EA, shear = (-nx * s + nz * c) / GA;
      const double dx = stretch * c - shear * s, dz = stretch * s + shear * c;
      return Eigen::Vector4d(dx, dz, z[3] / EI, -(dx * nz - dz * nx));
    };
    for (int k = 0; k < steps; ++k) {
      const Eigen::Vector4d k1 = rate(y), k2 = rate(y + 0.5 * ds * k1), k3 = rate(y + 0.5 * ds * k2),
                            k4 = rate(y + ds * k3);
      y += ds / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    }
    return y;
  }

  /// The apex end conditions at deflection w, dimensionless: position (0, h - w) over a, and the
  /// clamped angle (or the zero moment over EA a).
  Eigen::Vector3d residual(const Eigen::Vector3d& u, double w) const {
    const Eigen::Vector4d y = shoot(u);
    return {y[0] / a, (y[1] - (h - w)) / a, pinned ? y[3] / (EA * a) : y[2] - angle()};
  }

  /// Newton on the shooting unknowns u (from the given start), finite-difference Jacobian;
  /// returns the drive's force on the apex, downwards positive: -2 n_z.
  double drive_force(Eigen::Vector3d& u, double w) const {
    const double force = EA * std::pow(h / a, 3);
    const Eigen::Vector3d scale(force, force, pinned ? 1.0 : force * a);
    for (int it = 0; it < 50; ++it) {
      const Eigen::Vector3d r = residual(u, w);
      if (r.cwiseAbs().maxCoeff() < 1e-12) return -2 * u[1];
      Eigen::Matrix3d J;
      for (int j = 0; j < 3; ++j) {
        Eigen::Vector3d du = Eigen::Vector3d::Zero();
        du[j] = 1e-7 * scale[j];
        J.col(j) = (residual(u + du, w) - residual(u - du, w)) / (2 * du[j]);
      }
      u -= J.partialPivLu().solve(r);
    }
    TANGLE_CHECK(false, "elastica truss: shooting did not converge at w = " + std::to_string(w));
    return -2 * u[1];
  }
};

}  // namespace

ElasticaLimit arch_elastica_limit(const ArchOptions& o, bool pinned) {
  const double pi = 3.14159265358979323846, D = o.diameter, E = o.young_modulus;
  ElasticaMember m;
  m.a = o.half_span;
  m.h = o.rise;
  m.EA = E * pi * D * D / 4;
  m.GA = E / (2 * (1 + o.poisson_ratio)) * pi * D * D / 4;
  m.EI = E * pi * std::pow(D, 4) / 64;
  m.pinned = pinned;
  // March in w by h/50 from the stress-free state (each solve starts from the last) until the
  // force falls, then refine the maximum by golden section on the last two steps.
  Eigen::Vector3d u(0, 0, pinned ? m.angle() : 0);
  std::vector<double> w{0}, f{0};
  std::vector<Eigen::Vector3d> starts{u};
  while (w.size() < 3 || f.back() >= f[f.size() - 2]) {
    TANGLE_CHECK(w.back() < 2 * o.rise, "elastica truss: no limit point before w = 2 h");
    w.push_back(w.back() + o.rise / 50);
    f.push_back(m.drive_force(u, w.back()));
    starts.push_back(u);
  }
  const std::size_t k = w.size() - 3;
  double lo = w[k], hi = w.back();
  const double g = (std::sqrt(5.0) - 1) / 2;
  Eigen::Vector3d u1 = starts[k], u2 = starts[k];
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = m.drive_force(u1, x1), f2 = m.drive_force(u2, x2);
  while (hi - lo > 1e-7 * o.rise) {
    if (f1 > f2) {
      hi = x2, x2 = x1, f2 = f1, u2 = u1;
      x1 = hi - g * (hi - lo);
      f1 = m.drive_force(u1, x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, u1 = u2;
      x2 = lo + g * (hi - lo);
      f2 = m.drive_force(u2, x2);
    }
  }
  return f1 > f2 ? ElasticaLimit{f1, x1} : ElasticaLimit{f2, x2};
}

}  // namespace tangle::validation
