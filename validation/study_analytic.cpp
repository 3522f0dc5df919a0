// Section 5 of the report: analytic benchmarks, each against an independent reference.
#include "validation/analytic_benchmarks.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {

void study_analytic_benchmarks(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "5. Analytic benchmarks");
  std::vector<std::vector<std::string>> rows;
  const std::vector<BenchmarkResult> results = run_analytic_benchmarks(c.quick);
  for (const BenchmarkResult& b : results)
    rows.push_back({b.name, b.quantity, format("%.8g", b.value), format("%.8g", b.reference), format("%.3g", b.error),
                    format("%.3g", b.tolerance), seconds(b.wall_seconds), b.reference_doc});
  rep.table({"benchmark", "quantity", "value", "reference", "relative error", "tolerance", "wall [s]", "reference from"},
            rows);
  for (const BenchmarkResult& b : results)
    rep.check(b.error <= b.tolerance, b.name + format(": relative error %.3g within %.3g", b.error, b.tolerance));
}

}  // namespace tangle::validation
