// Section 3 of the report: convergence in sphere spacing, load increment, Newton tolerance and
// time step.
#include <cmath>
#include <functional>

#include "src/io/csv.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

/// One parameter refined over values: each run's strength and its change from the previous.
struct Series {
  std::string parameter;               ///< e.g. "sphere spacing s"
  std::vector<std::string> labels;     ///< e.g. "d", "d/2"
  std::vector<const PairRun*> runs;
};

/// Writes the series' table and returns the relative changes between successive converged runs
/// (NaN where a run did not converge).
std::vector<double> tabulate(Report& rep, const Series& s) {
  std::vector<std::vector<std::string>> rows;
  std::vector<double> changes;
  for (std::size_t j = 0; j < s.runs.size(); ++j) {
    const PairRun& r = *s.runs[j];
    double change = std::nan("");
    if (j > 0 && r.converged() && s.runs[j - 1]->converged()) change = relative_error(r.strength, s.runs[j - 1]->strength);
    if (j > 0) changes.push_back(change);
    rows.push_back({s.labels[j], run_cell(r), r.converged() ? format("%.4f", r.u_peak_over_l) : "-",
                    j > 0 ? percent(change) : "", seconds(r.wall_seconds)});
  }
  rep.table({s.parameter, "strength", "u/l at peak", "change from the previous", "wall [s]"}, rows);
  return changes;
}

/// One numerical setting refined over `values` (labels "%g"), each run made by `run`: the
/// table, and the check that the last refinement changes the strength by less than `bound`.
void refine(StudyContext& c, const std::string& parameter, const std::vector<double>& values,
            const std::function<const PairRun&(double)>& run, double bound, const std::string& what) {
  Series series{parameter, {}, {}};
  for (double v : values) {
    series.labels.push_back(format("%g", v));
    series.runs.push_back(&run(v));
  }
  const std::vector<double> changes = tabulate(c.report, series);
  c.report.check(std::isfinite(changes.back()) && changes.back() < bound,
                 "the last " + what + " refinement changes the strength by less than " + percent(bound) + ": " +
                     percent(changes.back()));
}

}  // namespace

void study_convergence(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "3. Convergence");
  rep.paragraph("Each parameter refined with the others at their defaults (theta = 90 deg); the change of the "
                "strength between successive refinements must be below the tolerance given. For the sphere spacing "
                "the paper reports under 10 % change from s = d to finer spacings. At its K_n = 1e5 N/m, though, "
                "the latch's compliance is mostly that of its contacts (overlaps reach a third of d), and the "
                "contact stiffness of a leg on a crown grows with the number of sphere pairs that touch, 1 / s; "
                "the spacing study is therefore also run with K_n = 1e7 N/m, where bending dominates.");

  const std::vector<int> divisions = c.quick ? std::vector<int>{1, 2} : std::vector<int>{1, 2, 3};
  const std::vector<double> stiffnesses = c.quick ? std::vector<double>{1e7} : std::vector<double>{1e5, 1e7};
  for (double k_n : stiffnesses) {
    rep.heading(3, format("Sphere spacing (explicit path, default pull, mu = 0.3, K_n = %g N/m)", k_n));
    Series spacing{"sphere spacing s", {}, {}};
    for (int n : divisions) {
      spacing.labels.push_back(n == 1 ? "d" : format("d/%d", n));
      spacing.runs.push_back(&c.runner.run(pair_sets(90, 0.3, {"shapes.staple.spacing=" + format_number(0.45e-3 / n),
                                                                "contact.normal_stiffness=" + format_number(k_n)})));
    }
    const std::vector<double> ds = tabulate(rep, spacing);
    for (std::size_t j = 0; j < ds.size(); ++j)
      rep.check(std::isfinite(ds[j]) && ds[j] < 0.10,
                format("K_n = %g N/m: spacing %s -> %s changes the strength by less than 10 %% (the paper's "
                       "figure): %s",
                       k_n, spacing.labels[j].c_str(), spacing.labels[j + 1].c_str(),
                       std::isfinite(ds[j]) ? percent(ds[j]).c_str() : "a run did not converge"));
  }

  rep.heading(3, "Load increment (quasi-static path, mu = 0)");
  refine(c, "largest increment / l", c.quick ? std::vector<double>{5e-3, 2e-3} : std::vector<double>{1e-2, 5e-3, 2e-3, 1e-3},
         [&](double h) -> const PairRun& {
           std::vector<std::string> extra = {"solver.max_increment=" + format_number(h)};
           if (h < 1e-3) extra.push_back("solver.increment=" + format_number(h));
           return c.runner.run(quasistatic_sets(90, 0, extra));
         },
         0.005, "increment");

  rep.heading(3, "Newton tolerance (quasi-static path, mu = 0)");
  refine(c, "tolerance", c.quick ? std::vector<double>{1e-5, 1e-7} : std::vector<double>{1e-4, 1e-6, 1e-8},
         [&](double t) -> const PairRun& {
           return c.runner.run(quasistatic_sets(90, 0, {"solver.tolerance=" + format_number(t)}));
         },
         0.001, "tolerance");

  rep.heading(3, "Friction smoothing (quasi-static path, mu = 0.3)");
  rep.paragraph("solver.friction_smoothing: the half-width, over the Coulomb cap's spring length, of the band where "
                "the incremental friction potential turns from sticking to sliding with a continuous Hessian. The "
                "bare potential (0) is the limit; it is not run here: its lag cycles at the cap, and at 3e-3 and "
                "below Newton creeps at the nearly bare kink on the slide after the peak and the run stops at the "
                "increment floor. The frictional strength depends on the path by about 0.5 % (the load increment, "
                "the start of each minimisation), so the check asks for a change below 1 %.");
  refine(c, "friction smoothing", c.quick ? std::vector<double>{3e-2, 1e-2} : std::vector<double>{1e-1, 3e-2, 1e-2},
         [&](double e) -> const PairRun& {
           return c.runner.run(quasistatic_sets(90, 0.3, {"solver.friction_smoothing=" + format_number(e)}));
         },
         0.01, "smoothing");

  rep.heading(3, "Time step (explicit path, default pull, mu = 0.3)");
  refine(c, "dt / dt_stable", c.quick ? std::vector<double>{0.5, 0.25} : std::vector<double>{0.5, 0.25, 0.125},
         [&](double f) -> const PairRun& { return c.runner.run(pair_sets(90, 0.3, {"solver.safety=" + format_number(f)})); },
         0.01, "time-step");
}

}  // namespace tangle::validation
