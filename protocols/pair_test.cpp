// The pair-strength protocol (docs/design.md §4.1): three staples A, B, C latched like chain
// links, the far leg and far half crown of A and C clamped and pulled apart along x (explicit:
// at constant speed; quasi-static: in displacement increments of the clamp separation u),
// F(u) = 1/2 (R_C.x - R_A.x) recorded until B is released (or the largest extension), strength
// and snaps summarised. The strength is the peak of F over the rows where B carries the load
// (its contact force at least pair_test.load_share of F, past the explicit path's ramp), so the
// clamps' start-up inertia is none; B is released once it has been latched (entanglement nets, src/analysis) to A or to C
// no longer for pair_test.release_extension. One recording, stopping and output code for both
// solution paths.
#include <algorithm>
#include <cmath>
#include <memory>

#include "protocols/pair_layout.hpp"
#include "protocols/protocol.hpp"
#include "protocols/run_setup.hpp"
#include "protocols/solution_path.hpp"
#include "src/analysis/entanglement.hpp"
#include "src/analysis/force_curve.hpp"
#include "src/core/errors.hpp"
#include "src/core/text.hpp"
#include "src/io/csv.hpp"
#include "src/io/vtk.hpp"
#include "src/scene/shapes.hpp"

namespace tangle {
namespace {

constexpr const char* kSection = "pair_test";
constexpr const char* kClampA = "clamp_A";
constexpr const char* kClampC = "clamp_C";
constexpr int kParticleA = 0, kParticleB = 1, kParticleC = 2;  ///< the order they are placed in

/// Forces below this fraction of the maximum are residual-level noise, not load.
constexpr double kContactNoise = 1e-4;

/// The [pair_test] section.
struct PairTestSpec {
  std::string shape;
  double gap_fraction;       ///< g / d [-]
  double pull_speed;         ///< speed of each clamp [m/s] (explicit path)
  double max_extension;      ///< stop at u / l = this at the latest [-]
  double release_extension;  ///< B is released after this u / l latched to A or C no longer [-]
  double load_share;         ///< B carries the load when its contact force is this share of F [-]
  double ramp_extension;     ///< the pull speed is reached smoothly over this u / l [-]
  double sample_extension;   ///< u / l between rows of the force series [-]

  explicit PairTestSpec(const ValueTable& t)
      : shape(t.text("shape")),
        gap_fraction(t.number("gap")),
        pull_speed(t.number("pull_speed")),
        max_extension(t.number("max_extension")),
        release_extension(t.number("release_extension")),
        load_share(t.number("load_share")),
        ramp_extension(t.number("ramp_extension")),
        sample_extension(t.number("sample_extension")) {}
};

/// The crown length l of the pair's staple [m].
double crown_of(const SceneSpec& scene, const PairTestSpec& p) {
  const ShapeSpec& shape = scene.shapes.at(p.shape);
  return find_shape_kind(shape.kind)->reference_length(shape.values);
}

/// The clamps' ramp: over it each clamp moves v T / 2, so the separation reaches ramp_extension l.
double ramp_time(const PairTestSpec& p, double l) { return p.ramp_extension * l / p.pull_speed; }

/// Total normal force [N] of the contacts between particle `b` and any other particle.
double contact_force_on(const System& sys, const Model& model, int b) {
  const SphereContactTerm* contacts = model.sphere_contacts();
  if (!contacts) return 0;
  const PairList& pairs = contacts->pairs();
  const ContactHistory& h = contacts->history();
  double total = 0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const int pa = sys.spheres.particle[pairs[k].first], pb = sys.spheres.particle[pairs[k].second];
    if ((pa == b) != (pb == b)) total += h.fn[k];
  }
  return total;
}

/// The pulling force: half the difference of the clamps' reactions along x [N].
double pull_force(const SolutionPath& path) { return 0.5 * (path.reaction(kClampC).x() - path.reaction(kClampA).x()); }

/// Is B latched to both A and C (its hold on the chain)?
bool b_holds(const System& sys) { return analysis::latched(sys, kParticleA, kParticleB) && analysis::latched(sys, kParticleB, kParticleC); }

/// The force series of a pull and what it says: when B first carried the load, the peak over
/// the loaded rows, when B stopped being latched, release.
class PairRecord {
 public:
  PairRecord(RunSetup& run, SolutionPath& path, const PairTestSpec& p, double l)
      : run_(run), path_(path), p_(p), l_(l), series_(run.path("pair_force.csv"), columns(path)),
        snapshots_(run.out_dir, "pair") {
    const double u_end = p.max_extension * l;
    u_snapshot_ = run.scene.output.snapshots > 0 ? u_end / run.scene.output.snapshots : HUGE_VAL;
  }

  /// Records the row at extension u [m].
  void add(double u) {
    const System& sys = run_.built.system;
    const double force = pull_force(path_);
    const double fb = contact_force_on(sys, *run_.model, kParticleB);
    if (!std::isfinite(force) || !std::isfinite(fb) || !std::isfinite(u))
      throw InvariantError("non-finite force or extension at u/l = " + format("%.4g", u / l_));
    const bool holds = b_holds(sys);
    if (us_.empty() && !holds)
      throw run_.scene.error(std::string(kSection) + ".shape",
                             "in the latched layout B is not latched to both A and C (no backbone crosses the other's "
                             "nets): this shape cannot be tested as a pair");
    // On the explicit path the clamps' ramp accelerates A and C: the force then is inertia.
    const bool past_ramp = !run_.solver || u >= p_.ramp_extension * l_;
    const bool loaded = past_ramp && fb > 0 && fb >= p_.load_share * std::abs(force);
    std::vector<double> row = {u, u / l_, force, force / force_unit(), fb, loaded ? 1.0 : 0.0, holds ? 1.0 : 0.0};
    for (double v : path_.series_values()) row.push_back(v);
    series_.add_row(row);
    us_.push_back(u);
    forces_.push_back(force);
    loaded_.push_back(loaded);
    largest_overlap_ = std::max(largest_overlap_, path_.max_overlap());
    if (loaded && u_load_onset_ < 0) u_load_onset_ = u;
    const bool at_peak = loaded && force > force_max_;
    if (at_peak) {
      force_max_ = force;
      u_at_max_ = u;
    }
    if (holds) u_unlatched_ = -1;
    else if (u_unlatched_ < 0) {
      u_unlatched_ = u;
      left_ = analysis::latched(sys, kParticleA, kParticleB) ? "C" : "A";
    }
    path_.after_row(at_peak);
    if (run_.scene.output.vtk && u >= next_snapshot_) {
      snapshots_.add(path_.snapshot_time(), sys, path_.forces());
      next_snapshot_ = u_snapshot_ * (std::floor(u / u_snapshot_) + 1);
    }
    if (us_.size() % 50 == 0) series_.flush();
  }

  /// B has been latched to A or to C no longer for the release extension.
  bool released() const { return u_unlatched_ >= 0 && us_.back() - u_unlatched_ >= p_.release_extension * l_; }

  /// The forces of the loaded rows, zero elsewhere: the curve whose peak is the strength.
  std::vector<double> loads() const {
    std::vector<double> f = forces_;
    for (std::size_t k = 0; k < f.size(); ++k)
      if (!loaded_[k] || std::abs(f[k]) < kContactNoise * force_max_) f[k] = 0;
    return f;
  }
  /// The largest contact overlap over the recorded rows, over the smallest sphere diameter [-].
  double largest_overlap_over_d() const {
    double d = HUGE_VAL;
    for (double r : run_.built.system.spheres.radius) d = std::min(d, 2 * r);
    return largest_overlap_ / d;
  }
  /// u [m] of the first loaded row (negative: none yet).
  double load_onset() const { return u_load_onset_; }
  /// u [m] from which B is latched to A or C no longer (negative: it holds), and which one it left.
  double unlatched_at() const { return u_unlatched_; }
  const std::string& left() const { return left_; }

  void flush() {
    series_.flush();
    path_.flush();
  }
  void final_snapshot() {
    if (run_.scene.output.vtk) snapshots_.add(path_.snapshot_time(), run_.built.system, path_.forces());
  }
  double force_unit() const { return run_.scene.materials.at(run_.scene.shapes.at(p_.shape).material).young_modulus * l_ * l_; }
  const std::vector<double>& extensions() const { return us_; }
  const std::vector<double>& forces() const { return forces_; }
  double force_max() const { return force_max_; }
  const std::string& series_path() const { return series_.path(); }

 private:
  static std::vector<std::string> columns(const SolutionPath& path) {
    std::vector<std::string> c = {"u_m",           "u_over_l", "force_N", "force_over_El2", "contact_force_B_N",
                                  "B_carries_load", "B_latched"};
    for (const std::string& name : path.series_columns()) c.push_back(name);
    return c;
  }

  RunSetup& run_;
  SolutionPath& path_;
  const PairTestSpec& p_;
  double l_;
  CsvTable series_;
  VtkSeries snapshots_;
  double u_snapshot_ = HUGE_VAL, next_snapshot_ = 0;
  std::vector<double> us_, forces_;
  std::vector<bool> loaded_;
  double force_max_ = 0, u_at_max_ = 0;
  double u_load_onset_ = -1, u_unlatched_ = -1;
  double largest_overlap_ = 0;
  std::string left_;  // the staple B is latched to no longer
};

/// pair_summary.csv: strength and snaps of the curve, with the path's own figures.
CurveSummary write_summary(RunSetup& run, const SolutionPath& path, const PairRecord& record, const PairTestSpec& p,
                           double l, bool released) {
  const SceneSpec& scene = run.scene;
  const CurveSummary curve = summarize_curve(record.extensions(), record.loads());
  const double theta = scene.shapes.at(p.shape).values.number("theta");
  const double mu = scene.table("contact")->number("friction");
  std::vector<std::string> columns = {"theta_deg",          "mu",       "strength_N",       "strength_over_El2",
                                      "u_at_peak_m",        "u_at_peak_over_l",   "first_snap_force_N",
                                      "first_snap_u_over_l", "snaps",    "released",         "largest_overlap_over_d",
                                      "wall_time_s"};
  const bool snapped = !curve.snaps.empty();
  std::vector<double> values = {theta,
                                mu,
                                curve.force_max,
                                curve.force_max / record.force_unit(),
                                curve.u_max,
                                curve.u_max / l,
                                snapped ? curve.snaps.front().force_peak : curve.force_max,
                                (snapped ? curve.snaps.front().u_peak : curve.u_max) / l,
                                double(curve.snaps.size()),
                                released ? 1.0 : 0.0,
                                record.largest_overlap_over_d(),
                                wall_seconds() - run.wall_start};
  if (run.solver) {
    columns.push_back("pull_speed_m_s");
    values.push_back(p.pull_speed);
  }
  for (const std::string& c : path.summary_columns()) columns.push_back(c);
  for (double v : path.summary_values()) values.push_back(v);
  CsvTable summary(run.path("pair_summary.csv"), columns);
  summary.add_row(values);
  summary.flush();
  return curve;
}

class PairTest : public Protocol {
 public:
  std::string section() const override { return kSection; }

  void add_keys(schema::Schema& s) const override {
    using namespace schema;
    s.add({kSection, Layout::Table, false,
           "The pair-strength protocol: three staples of one shape latched like chain links (A, B, C along x), the "
           "far leg and far half crown of A and C clamped and pulled apart. It places its own particles and "
           "groups: a scene with [pair_test] has no [[particles]] or [[groups]]."});
    s.add({of_type(Type::String, kSection, "shape", "", "", "Name of the staple shape of A, B and C."),
           bounded(flt(kSection, "gap", "0.01", "-", "Gap g between latched staples, as a fraction of d."), closed(0),
                   open(1)),
           bounded(flt(kSection, "pull_speed", "0.05", "m/s", "Speed of each clamp (the separation grows at twice it)."),
                   open(0)),
           bounded(flt(kSection, "max_extension", "1.0", "-",
                       "Largest extension u / l; the test stops there at the latest."),
                   open(0)),
           bounded(flt(kSection, "release_extension", "0.02", "-",
                       "B counts as released after this extension u / l latched no longer to A or to C (neither "
                       "staple's backbone crosses the other's nets)."),
                   open(0)),
           bounded(flt(kSection, "load_share", "0.1", "-",
                       "B carries the load, and a row counts toward the strength, when the contact force on B is at "
                       "least this share of the pulling force F (on the explicit path: past the ramp)."),
                   open(0), closed(1)),
           bounded(flt(kSection, "sample_extension", "1e-3", "-", "Extension u / l between rows of the force series."),
                   open(0)),
           bounded(flt(kSection, "ramp_extension", "0.01", "-",
                       "The pull speed is reached smoothly over this extension u / l (no start-up shock)."),
                   closed(0))});
  }

  void place(SceneSpec& scene) const override {
    const PairTestSpec p(*scene.table(kSection));
    SceneProblems problems;
    if (!scene.particles.empty())
      problems.add(scene, "particles", "[pair_test] places its own particles: remove [[particles]]");
    if (!scene.groups.empty()) problems.add(scene, "groups", "[pair_test] makes its own groups: remove [[groups]]");
    // A row past the end would be one step of the pull as long as the whole run, or longer.
    if (p.sample_extension > p.max_extension)
      problems.add(scene, "pair_test.sample_extension",
                   "a row of the force series every " + number_text(p.sample_extension) +
                       " l is beyond the largest extension pair_test.max_extension = " + number_text(p.max_extension) +
                       " l",
                   "-", number_text(p.sample_extension));
    const auto shape = scene.shapes.find(p.shape);
    if (shape == scene.shapes.end()) {
      std::vector<std::string> names;
      for (const auto& [name, s] : scene.shapes) names.push_back(name);
      problems.add(scene, "pair_test.shape", unknown_name_text("shape", p.shape, names));
    } else if (!find_shape_kind(shape->second.kind)->hooked) {
      problems.add(scene, "pair_test.shape", "the pair test needs a staple-like shape (kind \"staple\")");
    }
    problems.throw_if_any();
    place_staples(scene, p);
  }

  RunExtent extent(const SceneSpec& scene) const override {
    const PairTestSpec p(*scene.table(kSection));
    const double l = crown_of(scene, p);
    return {ramp_time(p, l) + p.max_extension * l / (2 * p.pull_speed), p.max_extension,
            "pair_test.max_extension, pair_test.ramp_extension and pair_test.pull_speed"};
  }

  std::optional<LoadParameter> load(const SceneSpec& scene) const override {
    const PairTestSpec p(*scene.table(kSection));
    const double l = crown_of(scene, p);
    // lambda = u, the change of the clamp separation: each clamp moves at the pull speed.
    return LoadParameter{2 * p.pull_speed, l, ramp_time(p, l)};
  }

  int run(RunSetup& run) const override {
    const SceneSpec& scene = run.scene;
    const PairTestSpec p(*scene.table(kSection));
    const double l = crown_of(scene, p);
    const std::unique_ptr<SolutionPath> path = make_solution_path(run, p.sample_extension * l);
    PairRecord record(run, *path, p, l);
    const double u_end = p.max_extension * l;
    run.log.info("pair test: theta = " + number_text(scene.shapes.at(p.shape).values.number("theta")) +
                 " deg, mu = " + number_text(scene.table("contact")->number("friction")) + ", pull speed " +
                 number_text(p.pull_speed) + " m/s per clamp, " + path->start_text() +
                 ", up to u/l = " + number_text(p.max_extension));
    bool released = false;
    Progress progress(run.log, "pair test", u_end, 2.0, Progress::Total::UpperBound);
    try {
      record.add(0);
      while (true) {
        const double u = path->advance();
        run.check_health("u/l = " + format("%.4g", u / l) + " (F = " + format("%.4g", record.forces().back()) + " N)",
                         path->max_overlap());
        record.add(u);
        progress.update(u, "F = " + format("%.4g", record.forces().back()) + " N");
        if ((released = record.released()) || u >= u_end) break;
      }
    } catch (...) {
      record.flush();
      run.log.info("stopped: the force series up to the failure is in " + record.series_path());
      throw;
    }
    record.flush();
    record.final_snapshot();
    const CurveSummary curve = write_summary(run, *path, record, p, l, released);
    const double theta = scene.shapes.at(p.shape).values.number("theta");
    run.plot("pair_force.csv", "pair_force.png", "u_over_l", "force_over_El2",
             "Pair strength, theta = " + number_text(theta) + " deg, mu = " +
                 number_text(scene.table("contact")->number("friction")),
             "u / l", "F / (E l^2)");
    log_result(run, *path, curve, record, l, released);
    return 0;
  }

  std::vector<std::pair<std::string, std::string>> sweep_aliases(const SceneSpec& scene) const override {
    const PairTestSpec p(*scene.table(kSection));
    return {{"theta", "shapes." + p.shape + ".theta"}, {"rate", "pair_test.pull_speed"}};
  }

  SweepSummary sweep_summary() const override {
    return {"pair_summary.csv",
            {"strength_N", "strength_over_El2", "u_at_peak_over_l", "first_snap_force_N", "first_snap_u_over_l",
             "snaps", "released", "largest_overlap_over_d", "wall_time_s"},
            "strength_over_El2",
            "F_max / (E l^2)"};
  }

 private:
  /// A, B, C fully latched (pair_layout.hpp); clamp_A (far leg and far half crown of A,
  /// x < x_A) moves to -x, clamp_C (x > x_C) to +x.
  static void place_staples(SceneSpec& scene, const PairTestSpec& p) {
    const ShapeSpec& shape = scene.shapes.at(p.shape);
    PairLayout layout;
    try {
      layout = fully_latched_layout(shape, p.gap_fraction);
    } catch (const InputError& e) {
      throw scene.error("pair_test.shape", e.what());
    }
    const char* names[3] = {"A", "B", "C"};
    for (int k = 0; k < 3; ++k)
      scene.particles.push_back({names[k], p.shape, layout.centre[k], layout.rotation_deg[k], kSection});
    const double x_A = layout.centre[0].x(), x_C = layout.centre[2].x();
    const double l = crown_of(scene, p), legs = shape.values.number("legs");
    const double far = 10 * (l + legs), tiny = 1e-3 * shape.sphere_diameter;
    GroupSpec a, c;
    a.name = kClampA;
    a.particles = {"A"};
    a.box_min = Vec3(x_A - far, -far, -far);
    a.box_max = Vec3(x_A - tiny, far, far);
    a.motion = GroupSpec::Motion::Velocity;
    a.velocity = Vec3(-p.pull_speed, 0, 0);
    c.name = kClampC;
    c.particles = {"C"};
    c.box_min = Vec3(x_C + tiny, -far, -far);
    c.box_max = Vec3(x_C + far, far, far);
    c.motion = GroupSpec::Motion::Velocity;
    c.velocity = Vec3(p.pull_speed, 0, 0);
    a.ramp_time = c.ramp_time = ramp_time(p, l);
    a.key = c.key = kSection;
    scene.groups.push_back(a);
    scene.groups.push_back(c);
  }

  static void log_result(RunSetup& run, const SolutionPath& path, const CurveSummary& curve, const PairRecord& record,
                         double l, bool released) {
    const double load_share = run.scene.table(kSection)->number("load_share");
    run.log.info("pair strength " + format("%.5g", curve.force_max) + " N (F/(E l^2) = " +
                 format("%.4e", curve.force_max / record.force_unit()) + ") at u/l = " + format("%.4g", curve.u_max / l) +
                 "; largest contact overlap " + format("%.3g", record.largest_overlap_over_d()) + " d");
    if (!curve.snaps.empty())
      run.log.info("first snap at u/l = " + format("%.4g", curve.snaps.front().u_peak / l) + ", F = " +
                   format("%.5g", curve.snaps.front().force_peak) + " N; " + std::to_string(curve.snaps.size()) +
                   " snaps");
    run.log.info(record.load_onset() >= 0
                     ? "B first carried the load at u/l = " + format("%.4g", record.load_onset() / l) +
                           " (contact force on B >= pair_test.load_share = " + number_text(load_share) +
                           " of F" + (run.solver ? ", past the clamps' ramp" : "") +
                           "): the strength is the peak from there"
                     : "B never carried the load (contact force on B below pair_test.load_share = " +
                           number_text(load_share) + " of F): strength 0");
    const double u_last = record.extensions().back();
    const std::string unlatched = format("%.4g", record.unlatched_at() / l);
    run.log.info(released ? "B released at u/l = " + format("%.4g", u_last / l) + ": latched to " + record.left() +
                                " no longer since u/l = " + unlatched + " (pair_test.release_extension)"
                 : record.unlatched_at() >= 0
                     ? "stopped at the largest extension u/l = " + format("%.4g", u_last / l) + " (B latched to " +
                           record.left() + " no longer since u/l = " + unlatched + ")"
                     : "stopped at the largest extension u/l = " + format("%.4g", u_last / l) +
                           " (B not released: still latched to A and C)");
    run.log.info(path.end_text() + " in " + format_duration(wall_seconds() - run.wall_start) + "; outputs in " +
                 run.out_dir);
  }
};

}  // namespace

const Protocol& pair_test_protocol() {
  static const PairTest protocol;
  return protocol;
}

}  // namespace tangle
