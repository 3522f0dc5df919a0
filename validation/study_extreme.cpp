// Section 4 of the report: stiff and extreme cases, on both paths, each ending converged or
// stopped with a named diagnosis: never a crash, never a NaN.
#include <cmath>

#include "src/io/csv.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

struct ExtremeCase {
  std::string name;
  double theta = 90, mu = 0.3;     ///< staple angle [deg] and friction coefficient
  std::vector<std::string> extra;  ///< further overrides of the default pair scene
  bool explicit_path, quasistatic_path;
  bool quick;                      ///< part of the quick study
  bool numerical_only = false;     ///< only a numerical setting differs: must give the default's strength
};

std::vector<ExtremeCase> extreme_cases() {
  return {
      {"K_n = 1e5 N/m (default)", 90, 0.3, {}, true, true, false},
      {"K_n = 1e7 N/m", 90, 0.3, {"contact.normal_stiffness=1e7"}, true, true, false},
      {"K_n = 1e9 N/m", 90, 0.3, {"contact.normal_stiffness=1e9"}, true, true, true},
      {"theta = 5 deg", 5, 0.3, {}, true, true, true},
      {"theta = 20 deg", 20, 0.3, {}, true, true, false},
      {"theta = 160 deg", 160, 0.3, {}, true, true, false},
      {"theta = 175 deg", 175, 0.3, {}, true, true, true},
      {"mu = 0", 90, 0, {}, true, true, false},
      {"mu = 1", 90, 1, {}, true, true, false},
      {"increments up to 0.1 l", 90, 0.3, {"solver.increment=0.1", "solver.max_increment=0.1"}, false, true, false, true},
      {"bonds 100x stiffer (E = 2e13 Pa)", 90, 0.3, {"materials.steel.young_modulus=2e13"}, true, true, false},
  };
}

}  // namespace

void study_extreme_cases(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "4. Stiff and extreme cases");
  rep.paragraph("The pair test (theta = 90 deg, mu = 0.3 unless named) on both paths. Each run must end converged "
                "or stop with a named diagnosis, and write no NaN; a run that times out or crashes fails. "
                "Iterations: time steps (explicit) or Newton iterations (quasi-static). Where both paths "
                "converge, their strengths are compared. A case that changes only a numerical setting (the "
                "increment) must also give the default setting's strength within 2 %: otherwise it is a silent "
                "wrong answer.");
  std::vector<std::vector<std::string>> rows;
  std::vector<std::pair<bool, std::string>> checks;
  for (const ExtremeCase& k : extreme_cases()) {
    if (c.quick && !k.quick) continue;
    const PairRun* ex = k.explicit_path ? &c.runner.run(pair_sets(k.theta, k.mu, k.extra)) : nullptr;
    const PairRun* qs = k.quasistatic_path ? &c.runner.run(quasistatic_sets(k.theta, k.mu, k.extra)) : nullptr;
    const bool both = ex && qs && ex->converged() && qs->converged();
    for (const auto& [r, path] : {std::pair<const PairRun*, std::string>{ex, "explicit"}, {qs, "quasi-static"}}) {
      if (!r) continue;
      const std::string end = acceptable_end(*r);
      checks.emplace_back(!end.empty(), k.name + ", " + path + ": " + (end.empty() ? outcome_name(r->outcome) : end) +
                                            (r->finite_outputs ? "" : ", NON-FINITE OUTPUT"));
      if (k.numerical_only && r->converged()) {
        // The same scene without the numerical setting, on the same path.
        const PairRun& ref = r == qs ? c.runner.run(quasistatic_sets(k.theta, k.mu)) : c.runner.run(pair_sets(k.theta, k.mu));
        const double gap = ref.converged() ? relative_error(r->strength, ref.strength) : std::nan("");
        checks.emplace_back(std::isfinite(gap) && gap <= 0.02,
                            k.name + ", " + path + format(": strength %.4g N within 2 %% of the default setting's "
                                                          "%.4g N: ",
                                                          r->strength, ref.strength) +
                                percent(gap));
      }
      rows.push_back({k.name, path, outcome_name(r->outcome),
                      r->converged() ? format("%.4g N at u/l = %.3f", r->strength, r->u_peak_over_l) : "-",
                      r->work > 0 ? format("%.0f", r->work) : "-", seconds(r->wall_seconds),
                      both ? percent(relative_error(ex->strength, qs->strength)) : "-",
                      shortened(r->diagnosis, 220)});
    }
  }
  rep.table({"case", "path", "outcome", "strength", "iterations", "wall [s]", "explicit vs quasi-static", "diagnosis"},
            rows);
  for (const auto& [passed, what] : checks) rep.check(passed, what);
}

}  // namespace tangle::validation
