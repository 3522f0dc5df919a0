// Section 7 of the report: the bundle pull on both paths. At each crown-leg angle one small pile
// is poured, settled and clawed on the explicit path; the quasi-static path pulls it, and the
// explicit path pulls the same pile at falling rates and masses. As the inertial number falls
// the explicit strength and F(eps) approach the quasi-static ones, at a cost in wall time that
// the table and the plot set against the quasi-static run's.
#include <cmath>

#include "src/core/errors.hpp"
#include "src/io/atomic_file.hpp"
#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

/// Twelve staples of crown-leg angle theta (a printf field) with a weight ratio of 1e7 and K_n
/// 1e6 to carry it, in a 32 x 16 mm box with claws of three rods 20 mm apart, settled by the
/// protocol's default criteria.
constexpr const char* kPileScene = R"(
[materials.steel]
young_modulus = 200e9
poisson_ratio = 0.3
density = 7850.0
[shapes.staple]
kind = "staple"
theta = %g
[contact]
normal_stiffness = 1e6
friction = 0.3
[bundle_test]
shape = "staple"
count = 12
seed = 3
box = [32e-3, 16e-3, 8e-3]
weight_ratio = 1e7
settle_time = 4.0
claw_rods = 3
claw_separation = 20e-3
claw_insertion = "lowered"
claw_speed = 0.2
pull_speed = 0.3
sample_strain = 0.005
snapshot_strain = 1.0
max_strain = 0.3
[solver]
mass_scale = 1e4
[output]
plots = false
vtk = false
)";

/// One bundle run of the study: its strength, F(eps) and wall time.
struct BundleRun {
  std::string label;
  double mass_scale = 0, speed = 0;  ///< explicit only
  bool ok = false;
  std::string why;  ///< of a run that did not end with exit 0
  double strength = 0, strain_at_peak = 0, wall = 0;
  std::vector<double> strain, force;
};

class BundleStudy {
 public:
  BundleStudy(StudyContext& c, double theta)
      : c_(c), dir_(c.runner.out_dir() + format("/bundle/theta%g", theta)), theta_(theta) {
    ensure_directory(dir_);
    write_file_atomically(scene(), format(kPileScene, theta));
  }
  std::string scene() const { return dir_ + "/pile.toml"; }
  std::string pile_state() const { return dir_ + "/pile/clawed.state"; }

  BundleRun run(const std::string& name, const std::string& label, const std::vector<std::string>& sets,
                const std::string& from = "") {
    BundleRun r;
    r.label = label;
    const std::string out = dir_ + "/" + name;
    std::vector<std::string> args = {c_.runner.executable(), "run", scene(), "--clean", "--out", out};
    if (!from.empty()) args.insert(args.end(), {"--from", from});
    for (const std::string& s : sets) args.insert(args.end(), {"--set", s});
    std::string command;
    for (const std::string& a : args) command += (command.empty() ? "" : " ") + a;
    ensure_directory(out);
    write_file_atomically(out + "/command.txt", command + "\n");
    c_.log.info(format("bundle study, theta %g: ", theta_) + label);
    const ProcessEnd end = wait_process(start_process(args, out + "/console.log"), c_.runner.time_limit());
    r.wall = end.wall_seconds;
    r.ok = end.exit_code == 0 && !end.timed_out;
    if (!r.ok) {
      r.why = end.timed_out ? "timed out" : "exit " + std::to_string(end.exit_code) + " (see " + out + "/console.log)";
      return r;
    }
    const CsvRows summary = read_csv(out + "/bundle_summary.csv");
    r.strength = summary.number(0, "strength_N");
    r.strain_at_peak = summary.number(0, "strain_at_peak");
    const CsvRows series = read_csv(out + "/bundle_force.csv");
    for (std::size_t k = 0; k < series.rows.size(); ++k) {
      r.strain.push_back(series.number(k, "strain"));
      r.force.push_back(series.number(k, "force_N"));
    }
    return r;
  }

 private:
  StudyContext& c_;
  std::string dir_;
  double theta_;
};

/// F of a series at strain e, linearly interpolated (NaN beyond its range).
double force_at(const BundleRun& r, double e) {
  for (std::size_t k = 1; k < r.strain.size(); ++k)
    if (r.strain[k] >= e) {
      const double t = (e - r.strain[k - 1]) / (r.strain[k] - r.strain[k - 1]);
      return r.force[k - 1] + t * (r.force[k] - r.force[k - 1]);
    }
  return std::nan("");
}

/// RMS difference of the run's F(eps) from the reference's over the reference's rows within the
/// run's range, over the reference strength; NaN when that range misses a tenth of the rows.
double curve_error(const BundleRun& r, const BundleRun& reference) {
  double sum = 0;
  std::size_t n = 0;
  for (std::size_t k = 0; k < reference.strain.size(); ++k) {
    const double f = force_at(r, reference.strain[k]);
    if (!std::isfinite(f)) continue;
    sum += (f - reference.force[k]) * (f - reference.force[k]);
    ++n;
  }
  return n >= 0.9 * double(reference.strain.size()) && n > 0 ? std::sqrt(sum / double(n)) / reference.strength
                                                             : std::nan("");
}

}  // namespace

/// The study at one crown-leg angle: its pile, the quasi-static pull, the explicit series, the
/// table, the plots and the checks.
void bundle_paths_at(StudyContext& c, double theta) {
  Report& rep = c.report;
  rep.heading(3, format("theta = %g deg", theta));
  const std::string tag = format("theta%g", theta);
  BundleStudy study(c, theta);
  const BundleRun pile = study.run("pile", "pour and claws (explicit)", {"bundle_test.max_strain=0.005"});
  if (!rep.check(pile.ok, "the pile is poured and clawed: " + (pile.ok ? std::string("done") : pile.why))) return;
  const std::string state = study.pile_state();
  const BundleRun qs = study.run("quasistatic", "quasi-static", {"solver.kind=quasistatic"}, state);
  if (!rep.check(qs.ok, "the quasi-static pull ends: " + (qs.ok ? std::string("done") : qs.why))) return;
  struct Case {
    double mass, speed;
  };
  // In falling v sqrt(mass scale): the last is the nearest to quasi-static.
  const std::vector<Case> cases = {{1e4, 0.3}, {1e4, 0.1}, {1e4, 0.03}, {1e4, 0.01}, {1e3, 0.03}};
  std::vector<BundleRun> runs;
  for (const Case& k : cases) {
    const std::string name = format("explicit_m%g_v%g", k.mass, k.speed);
    BundleRun r = study.run(name, format("explicit, mass x %g, v = %g m/s", k.mass, k.speed),
                            {"solver.mass_scale=" + format_number(k.mass), "bundle_test.pull_speed=" + format_number(k.speed)},
                            state);
    r.mass_scale = k.mass;
    r.speed = k.speed;
    runs.push_back(std::move(r));
  }
  std::vector<std::vector<std::string>> rows = {
      {"quasi-static", "-", format("%.4g N", qs.strength), format("%.3g", qs.strain_at_peak), "-", "-", seconds(qs.wall)}};
  std::vector<double> inertia, strength_error, curve, wall;
  for (const BundleRun& r : runs) {
    const double e = r.ok ? relative_error(r.strength, qs.strength) : std::nan("");
    const double ce = r.ok ? curve_error(r, qs) : std::nan("");
    rows.push_back({r.label, format("%.3g", r.speed * std::sqrt(r.mass_scale)),
                    r.ok ? format("%.4g N", r.strength) : "failed: " + r.why, r.ok ? format("%.3g", r.strain_at_peak) : "-",
                    percent(e), percent(ce), seconds(r.wall)});
    inertia.push_back(r.speed * std::sqrt(r.mass_scale));
    strength_error.push_back(e);
    curve.push_back(ce);
    wall.push_back(r.wall);
  }
  rep.table({"path", "v sqrt(mass scale) [m/s]", "strength", "strain at peak", "strength error", "F(eps) error",
             "wall [s]"},
            rows);
  c.plot("bundle_error_vs_inertia_" + tag, {"v_sqrt_mass_scale", "strength_error", "curve_error"},
         {inertia, strength_error, curve}, format("Bundle pull at theta %g: explicit against quasi-static", theta),
         "v sqrt(mass scale) [m/s]", "relative error", true, true, false);
  const std::string wall_title =
      format("Bundle pull at theta %g: explicit error against wall time (quasi-static: ", theta) + seconds(qs.wall) + ")";
  c.plot("bundle_error_vs_wall_" + tag, {"wall_s", "strength_error"}, {wall, strength_error}, wall_title,
         "wall time [s]", "strength error", true, true, true);
  const std::size_t slowest = runs.size() - 1;
  rep.check(runs[slowest].ok && strength_error[slowest] < 0.05,
            "at the smallest inertial number the explicit strength is within 5 % of the quasi-static one: " +
                percent(strength_error[slowest]));
  rep.check(runs[0].ok && runs[slowest].ok && strength_error[slowest] < strength_error[0],
            "the explicit strength approaches the quasi-static one as the inertial number falls: " +
                percent(strength_error[0]) + " at the largest, " + percent(strength_error[slowest]) + " at the smallest");
  rep.check(runs[slowest].ok && qs.wall < runs[slowest].wall,
            "the quasi-static pull costs less wall time than the explicit pull that comes within 5 %: " + seconds(qs.wall) +
                " against " + seconds(runs[slowest].wall));
}

void study_bundle_paths(StudyContext& c) {
  if (c.planning || c.quick) return;
  c.report.heading(2, "7. The bundle pull on both paths");
  c.report.paragraph(
      "At each of theta = 60 and 90 deg one pile of 12 staples (mu = 0.3, K_n = 1e6 N/m, E l^2 / (m g) = 1e7) is "
      "poured, settled and clawed once on the explicit path (claws 20 mm apart). The quasi-static path pulls it to "
      "strain 0.3; the explicit path pulls the same pile (`--from clawed.state`) at falling speeds v and mass "
      "scales. Each explicit run's strength (largest force up to strain 0.3) and its F(eps) are compared with the "
      "quasi-static ones (the curve error is the RMS difference over the quasi-static rows, over its strength); "
      "v sqrt(mass scale) orders the runs by their inertial number, as in section 2.");
  for (double theta : {60.0, 90.0}) bundle_paths_at(c, theta);
}

}  // namespace tangle::validation
