// The pair-strength protocol (DESIGN 4.1), one recording, stopping and output code for both
// solution paths: pull the clamps of A and C apart (explicit: at constant speed; quasi-static:
// in displacement increments), record F(u) = 1/2 (R_C.x - R_A.x), stop when B is released (or
// at the largest extension), summarise strength and snaps.
#include <cmath>
#include <cstdio>
#include <memory>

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

/// Forces below this fraction of the maximum are residual-level noise, not load.
constexpr double kContactNoise = 1e-4;

/// What the protocol needs of a solution path.
class PairPath {
 public:
  virtual ~PairPath() = default;
  /// Moves on to the next row of the force series; returns the clamp separation change u [m].
  virtual double advance() = 0;
  virtual Vec3 reaction(const std::string& group) const = 0;
  virtual const PairList& pairs() const = 0;
  virtual const ContactHistory& history() const = 0;
  virtual const std::vector<Vec3>& forces() const = 0;
  virtual double max_overlap() const = 0;
  /// Label of a VTK snapshot (simulated time, or u on the quasi-static path).
  virtual double snapshot_time() const = 0;
  /// Path-specific columns of the force series and the summary, and their values now.
  virtual std::vector<std::string> series_columns() const = 0;
  virtual std::vector<double> series_values() const = 0;
  virtual std::vector<std::string> summary_columns() const = 0;
  virtual std::vector<double> summary_values() const = 0;
  virtual std::string start_text() const = 0;
  virtual std::string end_text() const = 0;
  /// Called after each row (the row is the peak so far when `at_peak`) and at the end, also on failure.
  virtual void after_row(bool /*at_peak*/) {}
  virtual void flush() {}
};

/// The pulling force: half the difference of the clamps' reactions along x [N].
double pull_force(const PairPath& path) {
  return 0.5 * (path.reaction("clamp_C").x() - path.reaction("clamp_A").x());
}

class ExplicitPairPath : public PairPath {
 public:
  ExplicitPairPath(RunSetup& run, double l) : run_(run), s_(*run.solver) {
    const PairTestSpec& p = *run.scene.pair_test;
    steps_per_sample_ = std::max(1L, std::lround(p.sample_extension * l / (2 * p.pull_speed * s_.time_step())));
  }
  double advance() override {
    for (long k = 0; k < steps_per_sample_; ++k) s_.step();
    return s_.group("clamp_C").displacement_at(s_.time()).x() - s_.group("clamp_A").displacement_at(s_.time()).x();
  }
  Vec3 reaction(const std::string& g) const override { return s_.reaction(g); }
  const PairList& pairs() const override { return s_.neighbours().pairs(); }
  const ContactHistory& history() const override { return s_.history(); }
  const std::vector<Vec3>& forces() const override { return s_.forces(); }
  double max_overlap() const override { return s_.last_stats().max_overlap; }
  double snapshot_time() const override { return s_.time(); }
  std::vector<std::string> series_columns() const override { return {"kinetic_energy_J", "time_s"}; }
  std::vector<double> series_values() const override { return {s_.kinetic_energy(), s_.time()}; }
  std::vector<std::string> summary_columns() const override {
    return {"pull_speed_m_s", "mass_scale", "steps", "time_step_s"};
  }
  std::vector<double> summary_values() const override {
    return {run_.scene.pair_test->pull_speed, run_.scene.solver.mass_scale, double(s_.steps()), s_.time_step()};
  }
  std::string start_text() const override {
    return "explicit, pull speed " + fmt("%g", run_.scene.pair_test->pull_speed) + " m/s per clamp, " +
           std::to_string(steps_per_sample_) + " steps per sample";
  }
  std::string end_text() const override { return std::to_string(s_.steps()) + " steps"; }

 private:
  RunSetup& run_;
  ExplicitSolver& s_;
  long steps_per_sample_ = 1;
};

class QuasiStaticPairPath : public PairPath {
 public:
  QuasiStaticPairPath(RunSetup& run, double l)
      : run_(run),
        s_(*run.quasistatic),
        l_(l),
        table_(run.path("increments.csv"), increment_columns(s_.options().cross_check)) {}
  double advance() override {
    const IncrementRecord& r = s_.advance();
    const double force = s_.load_force();
    if (r.cross_checked) {
      ++cross_checked_;
      const double gap = std::abs(r.cross_check_force - force);
      cross_check_gap_ = std::max(cross_check_gap_, gap);
      if (r.stability == Stability::Stable) cross_check_stable_gap_ = std::max(cross_check_stable_gap_, gap);
    }
    if (force > peak_force_) {  // the other solver's force at the peak increment
      peak_force_ = force;
      peak_cross_checked_ = r.cross_checked;
      cross_check_strength_ = r.cross_checked ? r.cross_check_force : 0.0;
    }
    cross_check_misses_ += r.cross_check_missed;
    iterations_ += r.iterations;
    solves_ += r.solves;
    friction_ += r.friction_iterations;
    snaps_ += r.snap;
    // The first few of each event are logged; increments.csv has them all.
    const int shown = 5;
    if (!r.friction_settled && ++unsettled_ <= shown)
      run_.log.warn("u/l = " + fmt("%.5g", r.load / l_) + ": the friction lag did not settle at the smallest increment "
                    "(accepted; see friction_settled in increments.csv)" +
                    (unsettled_ == shown ? std::string("; further ones are not logged") : std::string()));
    if (r.stability == Stability::Unstable && ++unstable_ <= shown)
      run_.log.warn("u/l = " + fmt("%.5g", r.load / l_) + ": accepted a marginally unstable equilibrium (no lower "
                    "energy along its negative curvature; stable = 0 in increments.csv)" +
                    (unstable_ == shown ? std::string("; further ones are not logged") : std::string()));
    if (r.snap && snaps_ <= shown)
      run_.log.info("limit point at u/l = " + fmt("%.5g", (r.load - r.increment) / l_) + ": snap to the next stable "
                    "equilibrium, energy released " + fmt("%.4g", r.energy_released) + " J" +
                    (snaps_ == shown ? std::string("; further ones are not logged (see snap in increments.csv)")
                                     : std::string()));
    return r.load;
  }
  void after_row(bool at_peak) override {
    const IncrementRecord& r = s_.last();
    if (r.index > 0 && r.index != last_written_) {
      last_written_ = r.index;
      const double force = pull_force(*this);
      std::vector<double> row = {double(r.index), r.load, r.load / l_, r.increment / l_, force, r.energy,
                                 double(r.iterations), double(r.linear_solves), double(r.shifts),
                                 double(r.friction_iterations), double(r.solves), double(r.rebuilds), double(r.attempts),
                                 r.residual, r.stability == Stability::Stable ? 1.0 : 0.0, double(r.stick), double(r.slip),
                                 r.snap ? 1.0 : 0.0, r.friction_settled ? 1.0 : 0.0, r.energy_released, r.max_motion,
                                 r.max_slide, r.wall_seconds};
      if (s_.options().cross_check) {
        // reached: 1 compared, 0 the other solver found no equilibrium there, -1 not compared (a snap)
        row.push_back(r.cross_checked ? 1.0 : r.cross_check_missed ? 0.0 : -1.0);
        row.push_back(r.cross_checked ? r.cross_check_force : 0.0);
      }
      table_.add_row(row);
      if (r.index % 50 == 0) table_.flush();
    }
    if (at_peak) write_contacts();
  }
  void flush() override { table_.flush(); }
  Vec3 reaction(const std::string& g) const override { return s_.reaction(g); }
  const PairList& pairs() const override { return s_.neighbours().pairs(); }
  const ContactHistory& history() const override { return s_.history(); }
  const std::vector<Vec3>& forces() const override { return s_.forces(); }
  double max_overlap() const override { return s_.max_overlap(); }
  double snapshot_time() const override { return s_.load(); }
  std::vector<std::string> series_columns() const override {
    return {"increment", "energy_J", "iterations", "stick", "slip"};
  }
  std::vector<double> series_values() const override {
    const IncrementRecord& r = s_.last();
    return {double(r.index), r.energy, double(r.iterations), double(r.stick), double(r.slip)};
  }
  std::vector<std::string> summary_columns() const override {
    std::vector<std::string> c = {"increments", "iterations", "iterations_per_increment", "solves", "limit_point_snaps",
                                  "unsettled_friction_increments", "unstable_increments", "kinsol_fallbacks"};
    if (s_.options().cross_check)
      c.insert(c.end(), {"cross_checked_increments", "cross_check_misses", "cross_check_peak_compared",
                         "cross_check_strength_N", "cross_check_max_gap_N", "cross_check_max_gap_stable_N"});
    return c;
  }
  std::vector<double> summary_values() const override {
    const double n = std::max(1.0, double(s_.increments()));
    std::vector<double> v = {double(s_.increments()), double(iterations_), iterations_ / n, double(solves_),
                             double(snaps_), double(unsettled_), double(unstable_), double(s_.kinsol_fallbacks())};
    if (s_.options().cross_check)
      v.insert(v.end(), {double(cross_checked_), double(cross_check_misses_), peak_cross_checked_ ? 1.0 : 0.0,
                         cross_check_strength_, cross_check_gap_, cross_check_stable_gap_});
    return v;
  }
  std::string start_text() const override {
    return std::string("quasi-static (") +
           (s_.options().nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? "kinsol" : "newton") +
           "), first increment u/l = " + fmt("%g", s_.options().increment / l_);
  }
  std::string end_text() const override {
    return std::to_string(s_.increments()) + " increments (" + std::to_string(snaps_) + " limit-point snaps, " +
           std::to_string(unsettled_) + " with an unsettled friction lag), " + std::to_string(iterations_) + " iterations (" +
           fmt("%.3g", iterations_ / std::max(1.0, double(s_.increments()))) + " per increment), " +
           std::to_string(solves_) + " solves" +
           (s_.options().nonlinear == QuasiStaticOptions::Nonlinear::Kinsol
                ? " (" + std::to_string(s_.kinsol_fallbacks()) + " proximal steps where KINSOL stalled taken by the "
                  "Newton minimiser)"
                : std::string()) +
           (s_.options().cross_check
                ? "; cross-check: " + std::string(other_solver_name()) + " on the same increments from the same starts " +
                      (peak_cross_checked_ ? "gives " + fmt("%.8g", cross_check_strength_) + " N at the peak increment; "
                                           : std::string("found no equilibrium at the peak increment; ")) +
                      std::to_string(cross_checked_) +
                      " compared, largest pair-force gap " + fmt("%.3g", cross_check_gap_) + " N (" +
                      fmt("%.3g", cross_check_stable_gap_) + " N at stable equilibria), " +
                      std::to_string(cross_check_misses_) + " where it found no equilibrium"
                : std::string());
  }

 private:
  static std::vector<std::string> increment_columns(bool cross_check) {
    std::vector<std::string> c = {"increment", "u_m", "u_over_l", "du_over_l", "force_N", "energy_J", "iterations",
                                  "linear_solves", "shifts", "friction_iterations", "solves", "rebuilds", "attempts",
                                  "residual", "stable", "stick", "slip", "snap", "friction_settled",
                                  "energy_released_J", "max_motion_m", "max_slide_m", "wall_time_s"};
    if (cross_check) c.insert(c.end(), {"cross_check_reached", "cross_check_force_N"});
    return c;
  }
  const char* other_solver_name() const {
    return s_.options().nonlinear == QuasiStaticOptions::Nonlinear::Kinsol ? "newton" : "kinsol";
  }
  /// The contacts of the peak state with their stick/slip state: contacts_at_peak.csv.
  void write_contacts() {
    const System& sys = run_.built.system;
    const PairList& pairs = s_.neighbours().pairs();
    const std::vector<ContactState> st = s_.contact_states();
    CsvTable t(run_.path("contacts_at_peak.csv"),
               {"sphere_a", "sphere_b", "particle_a", "particle_b", "overlap_m", "normal_force_N", "spring_m", "state"});
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (st[k] == ContactState::Open) continue;
      const int a = pairs[k].first, b = pairs[k].second;
      t.add_row({double(a), double(b), double(sys.spheres.particle[a]), double(sys.spheres.particle[b]),
                 sphere_overlap(sys.spheres.x[a], sys.spheres.radius[a], sys.spheres.x[b], sys.spheres.radius[b]),
                 s_.history().fn[k], s_.history().xi[k].norm(), double(static_cast<int>(st[k]))});
    }
    t.flush();
  }

  RunSetup& run_;
  QuasiStaticSolver& s_;
  double l_;
  CsvTable table_;
  long iterations_ = 0, solves_ = 0, friction_ = 0, snaps_ = 0, unsettled_ = 0, unstable_ = 0;
  long cross_checked_ = 0, cross_check_misses_ = 0;
  double cross_check_gap_ = 0, cross_check_stable_gap_ = 0;  // largest |P_other - P|: all, stable equilibria [N]
  double peak_force_ = -HUGE_VAL;     // largest load force so far [N]
  bool peak_cross_checked_ = false;   // the other solver was compared at that increment
  double cross_check_strength_ = 0;   // its force there [N] (0 when not compared)
  int last_written_ = 0;
};

}  // namespace

int run_pair_test(RunSetup& run) {
  const SceneSpec& scene = run.scene;
  const PairTestSpec& p = *scene.pair_test;
  const ShapeSpec& shape = scene.shapes.at(p.shape);
  const double l = shape.crown, E = scene.materials.at(shape.material).young_modulus;
  const double force_unit = E * l * l;
  System& sys = run.built.system;
  const int particle_B = 1;
  std::unique_ptr<PairPath> path;
  if (run.quasistatic)
    path = std::make_unique<QuasiStaticPairPath>(run, l);
  else
    path = std::make_unique<ExplicitPairPath>(run, l);

  std::vector<std::string> columns = {"u_m", "u_over_l", "force_N", "force_over_El2", "contact_force_B_N"};
  for (const std::string& c : path->series_columns()) columns.push_back(c);
  CsvTable series(run.path("pair_force.csv"), columns);
  VtkSeries snapshots(run.out_dir, "pair");
  const double u_end = p.max_extension * l;
  const double u_snapshot = scene.output.snapshots > 0 ? u_end / scene.output.snapshots : HUGE_VAL;
  run.log.info("pair test: theta = " + fmt("%g", shape.theta_deg) + " deg, mu = " + fmt("%g", scene.contact.friction) +
               ", " + path->start_text() + ", up to u/l = " + fmt("%g", p.max_extension));

  std::vector<double> us, forces;
  double force_max = 0, u_at_max = 0, u_last_contact = 0, next_snapshot = 0;
  bool released = false, engaged = false;  // engaged: B has carried a contact force
  Progress progress(run.log, "pair test", u_end);
  auto record = [&](double u) {
    const double force = pull_force(*path);
    const double fb = contact_force_on(sys, path->pairs(), path->history(), particle_B);
    if (!std::isfinite(force) || !std::isfinite(fb) || !std::isfinite(u))
      throw InvariantError("non-finite force or extension at u/l = " + fmt("%.4g", u / l));
    std::vector<double> row = {u, u / l, force, force / force_unit, fb};
    for (double v : path->series_values()) row.push_back(v);
    series.add_row(row);
    us.push_back(u);
    forces.push_back(force);
    const bool at_peak = force > force_max;
    if (at_peak) {
      force_max = force;
      u_at_max = u;
    }
    // Contact forces at the residual level (a released B resting on a leg) are no contact.
    if (fb > 0 && fb > kContactNoise * force_max) {
      u_last_contact = u;
      engaged = true;
    }
    path->after_row(at_peak);
    if (scene.output.vtk && u >= next_snapshot) {
      snapshots.add(path->snapshot_time(), sys, path->forces());
      while (next_snapshot <= u) next_snapshot += u_snapshot;
    }
  };

  try {
    record(0);
    while (true) {
      const double u = path->advance();
      run.check_health("u/l = " + fmt("%.4g", u / l) + " (F = " + fmt("%.4g", forces.back()) + " N)",
                       path->max_overlap());
      record(u);
      progress.update(u, "F = " + fmt("%.4g", forces.back()) + " N");
      if (us.size() % 50 == 0) series.flush();
      // Released: B was loaded, the peak is behind, and B has carried no contact force since.
      // (Before B's legs touch, the clamps' start-up transient is no peak to be released from.)
      if (engaged && force_max > 0 && u > u_at_max && u - u_last_contact > p.release_extension * l) {
        released = true;
        break;
      }
      if (u >= u_end) break;
    }
  } catch (...) {
    series.flush();
    path->flush();
    run.log.info("stopped: the force series up to the failure is in " + series.path());
    throw;
  }
  series.flush();
  path->flush();
  if (scene.output.vtk) snapshots.add(path->snapshot_time(), sys, path->forces());

  // Forces below kContactNoise of the maximum (first touch, a released B) are no load: they
  // would read as snaps of a curve near zero.
  std::vector<double> loads = forces;
  for (double& f : loads)
    if (std::abs(f) < kContactNoise * force_max) f = 0;
  const CurveSummary curve = summarize_curve(us, loads);
  const double wall = wall_seconds() - run.wall_start;
  std::vector<std::string> summary_columns = {
      "theta_deg",          "mu",       "strength_N",          "strength_over_El2",
      "u_at_peak_m",        "u_at_peak_over_l", "first_snap_force_N", "first_snap_u_over_l",
      "snaps",              "released", "wall_time_s"};
  for (const std::string& c : path->summary_columns()) summary_columns.push_back(c);
  CsvTable summary(run.path("pair_summary.csv"), summary_columns);
  const bool snapped = !curve.snaps.empty();
  std::vector<double> values = {shape.theta_deg,
                                scene.contact.friction,
                                curve.force_max,
                                curve.force_max / force_unit,
                                curve.u_max,
                                curve.u_max / l,
                                snapped ? curve.snaps.front().force_peak : curve.force_max,
                                (snapped ? curve.snaps.front().u_peak : curve.u_max) / l,
                                double(curve.snaps.size()),
                                released ? 1.0 : 0.0,
                                wall};
  for (double v : path->summary_values()) values.push_back(v);
  summary.add_row(values);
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
  run.log.info(path->end_text() + " in " + format_duration(wall) + "; outputs in " + run.out_dir);
  return 0;
}

}  // namespace tangle
