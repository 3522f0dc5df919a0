#pragma once
// The pair strengths recorded in data/pair_strength_reference.csv (validated then against closed
// forms and the other path: validation/report), by case.
#include <string>
#include <vector>

#include "src/core/errors.hpp"
#include "src/io/csv.hpp"

namespace tangle::test {

struct ReferenceCase {
  std::string kind, nonlinear, theta, mu, normal_stiffness;
  double strength, u_at_peak, first_snap_force, snaps, work;
  std::string name() const {
    std::string n = kind + "_" + (kind == "explicit" ? "" : nonlinear + "_") + "theta" + theta + "_mu" + mu;
    for (char& c : n)
      if (c == '.') c = 'p';
    return n;
  }
};

inline std::vector<ReferenceCase> reference_cases() {
  const CsvRows csv = tangle::read_csv(std::string(TANGLE_SOURCE_DIR) + "/tests/app/data/pair_strength_reference.csv");
  std::vector<ReferenceCase> cases;
  for (std::size_t r = 0; r < csv.rows.size(); ++r) {
    auto text = [&](const char* name) { return csv.rows[r].at(csv.column(name)); };
    cases.push_back({text("kind"), text("nonlinear"), text("theta_deg"), text("mu"), text("normal_stiffness"),
                     csv.number(r, "strength_N"), csv.number(r, "u_at_peak_over_l"),
                     csv.number(r, "first_snap_force_N"), csv.number(r, "snaps"), csv.number(r, "work")});
  }
  return cases;
}

/// The recorded case of the default scene's K_n with this path, angle [deg] and friction, as
/// the CSV writes them ("90", "0.3"); nonlinear is ignored on the explicit path.
inline ReferenceCase recorded_case(const std::string& kind, const std::string& nonlinear, const std::string& theta,
                                   const std::string& mu) {
  for (const ReferenceCase& c : reference_cases())
    if (c.kind == kind && (kind == "explicit" || c.nonlinear == nonlinear) && c.theta == theta && c.mu == mu &&
        c.normal_stiffness == "100000")
      return c;
  throw InvariantError("no recorded pair case " + kind + " " + nonlinear + " theta " + theta + " mu " + mu);
}

}  // namespace tangle::test
