// Section 6 of the report: the reference study's pair-strength figure, strength against the
// crown-leg angle, on the quasi-static path (the mass-independent answer) with the explicit path
// beside it, for the paper's contacts, stiff contacts, and stiff contacts with plastic elbows,
// against the experiment's two stated figures.
#include <algorithm>
#include <cmath>
#include <limits>

#include "src/io/csv.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Yield stress of staple wire [Pa]: hard-drawn low-carbon steel wire (SAE 1008/1018, the
/// general wire rod of ASTM A510) yields at 480-650 MPa; the middle of that range.
constexpr double kYieldStress = 550e6;

/// The experiment's pair strengths stated in the reference study's text (its Fig. 2b) [N].
struct Measured {
  double theta, strength;
};
constexpr Measured kMeasured[] = {{20, 37}, {90, 9}};

struct Setting {
  std::string key, name;
  std::vector<std::string> sets;
};

std::vector<Setting> settings(bool quick) {
  const std::string stiff = "contact.normal_stiffness=1e7";
  std::vector<Setting> all = {
      {"a", "(a) the paper's contacts, K_n = 1e5 N/m (overlap limit 1.0 d)", {}},
      {"b", "(b) stiff contacts, K_n = 1e7 N/m", {stiff}},
      {"c", "(c) stiff contacts and plastic elbows, sigma_y = 550 MPa",
       {stiff, "shapes.staple.yield_stress=" + format_number(kYieldStress)}},
  };
  if (quick) all.resize(1);
  return all;
}

std::vector<double> thetas(bool quick) {
  if (quick) return {90};
  std::vector<double> t;
  for (double theta = 20; theta <= 120; theta += 10) t.push_back(theta);
  return t;
}

std::vector<double> mus(bool quick) { return quick ? std::vector<double>{0} : std::vector<double>{0, 0.3, 0.6}; }

/// The explicit path's slowest affordable pull for the full study (v sqrt(m_s) = 0.16, within
/// about 2 % of the rate-free strength at theta = 90 deg in section 2); the quick study pulls
/// at the default scene's rate.
std::vector<std::string> explicit_rate(bool quick) {
  if (quick) return {};
  return {"pair_test.pull_speed=0.05", "solver.mass_scale=10"};
}

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// "34.6 N (1.15e-06), overlap 0.64 d" or the run's outcome and diagnosis.
std::string strength_cell(const PairRun& r) {
  if (!r.converged()) return run_cell(r);
  std::string cell = format("%.4g N (%.3g)", r.strength, r.summary.at("strength_over_El2"));
  if (r.summary.count("largest_overlap_over_d")) cell += format(", overlap %.2g d", r.summary.at("largest_overlap_over_d"));
  return cell;
}

double strength_or_nan(const PairRun& r) { return r.converged() ? r.strength : kNaN; }

/// The quasi-static and explicit runs of one point.
struct Point {
  const PairRun* quasistatic;
  const PairRun* explicit_run;
};

/// The table, plot and checks of one setting.
void setting_section(StudyContext& c, const Setting& s, std::vector<std::vector<Point>>& points) {
  Report& rep = c.report;
  const std::vector<double> th = thetas(c.quick), mu = mus(c.quick);
  points.assign(th.size(), std::vector<Point>(mu.size()));
  std::vector<std::string> headers = {"theta [deg]"};
  for (double m : mu)
    for (const char* path : {"quasi-static", "explicit"}) headers.push_back(format("mu = %g, %s", m, path));
  std::vector<std::vector<std::string>> rows;
  std::vector<std::string> columns = {"theta_deg"};
  for (const char* path : {"quasistatic", "explicit"})
    for (double m : mu) columns.push_back(format("%s mu=%g", path, m));
  columns.push_back("experiment");
  std::vector<std::vector<double>> values(columns.size());
  int acceptable = 0, runs = 0;
  std::vector<double> gaps;
  std::string unacceptable;
  for (std::size_t i = 0; i < th.size(); ++i) {
    std::vector<std::string> row = {format("%g", th[i])};
    values[0].push_back(th[i]);
    for (std::size_t j = 0; j < mu.size(); ++j) {
      const PairRun& qs = c.runner.run(quasistatic_sets(th[i], mu[j], s.sets));
      const PairRun& ex = c.runner.run(pair_sets(th[i], mu[j], joined(s.sets, explicit_rate(c.quick))));
      points[i][j] = {&qs, &ex};
      row.push_back(strength_cell(qs));
      row.push_back(strength_cell(ex));
      values[1 + j].push_back(strength_or_nan(qs));
      values[1 + mu.size() + j].push_back(strength_or_nan(ex));
      for (const PairRun* r : {&qs, &ex}) {
        ++runs;
        if (!acceptable_end(*r).empty()) ++acceptable;
        else unacceptable += format(" theta %g mu %g (%s);", th[i], mu[j], outcome_name(r->outcome));
      }
      if (qs.converged() && ex.converged()) gaps.push_back(relative_error(ex.strength, qs.strength));
    }
    double measured = kNaN;
    for (const Measured& m : kMeasured)
      if (m.theta == th[i]) measured = m.strength;
    values.back().push_back(measured);
    rows.push_back(row);
  }
  rep.heading(3, s.name);
  rep.table(headers, rows);
  c.plot("paper_" + s.key, columns, values, "Pair strength against theta, " + s.name, "theta [deg]",
         "pair strength [N] (log)", false, true, true);
  rep.check(acceptable == runs, format("%s: %d of %d runs converged or stopped with a diagnosis", s.name.c_str(),
                                       acceptable, runs) +
                                    (unacceptable.empty() ? "" : ", not:" + unacceptable));
  if (gaps.empty()) return;
  std::sort(gaps.begin(), gaps.end());
  const double median = gaps[gaps.size() / 2];
  // The default pull's inertia adds about 5 % at theta = 90 deg (section 2).
  const double tolerance = c.quick ? 0.08 : 0.05;
  rep.check(median <= tolerance, s.name + ": explicit within " + percent(tolerance) +
                                " of quasi-static at the median of the " +
                                std::to_string(gaps.size()) + " points both converged: " + percent(median) +
                                " (largest " + percent(gaps.back()) + ")");
}

/// The experiment against setting (c) at the paper's friction, and the yield stress the model
/// would need at theta = 90 deg (linear in sigma_y between the two nearest of a short sweep).
void calibration_section(StudyContext& c, const std::vector<std::vector<Point>>& plastic) {
  Report& rep = c.report;
  const std::vector<double> th = thetas(false), mu = mus(false);
  const std::size_t paper_mu = 1;  // mu = 0.3
  rep.heading(3, "Against the experiment");
  std::vector<std::vector<std::string>> rows;
  bool all_within = true;
  for (const Measured& m : kMeasured) {
    const std::size_t i = static_cast<std::size_t>(std::find(th.begin(), th.end(), m.theta) - th.begin());
    const PairRun& qs = *plastic[i][paper_mu].quasistatic;
    const double ratio = qs.converged() ? qs.strength / m.strength : kNaN;
    all_within = all_within && std::abs(ratio - 1) <= 0.3;
    rows.push_back({format("%g", m.theta), format("%g N", m.strength), strength_cell(qs),
                    std::isfinite(ratio) ? format("%.2f", ratio) : "-"});
  }
  rep.table({"theta [deg]", "experiment", "(c) quasi-static, mu = 0.3", "model / experiment"}, rows);
  std::vector<std::vector<std::string>> sweep_rows;
  std::vector<double> yields = {150e6, 300e6, kYieldStress, 800e6}, at90;
  for (double sy : yields) {
    std::vector<std::string> row = {format("%g", sy / 1e6)};
    for (const Measured& m : kMeasured) {
      const PairRun& r = c.runner.run(quasistatic_sets(
          m.theta, mu[paper_mu], {"contact.normal_stiffness=1e7", "shapes.staple.yield_stress=" + format_number(sy)}));
      row.push_back(strength_cell(r));
      if (m.theta == 90) at90.push_back(strength_or_nan(r));
    }
    sweep_rows.push_back(row);
  }
  rep.paragraph("The same model, quasi-static, mu = 0.3, over the yield stress (not a calibration this project "
                "adopts: the wire's yield stress is a material property, and it is the value above):");
  rep.table({"sigma_y [MPa]", "theta = 20 deg", "theta = 90 deg"}, sweep_rows);
  std::string needed = "no bracket of the experiment's 9 N at theta = 90 deg in the sweep";
  for (std::size_t k = 0; k + 1 < yields.size(); ++k)
    if (std::isfinite(at90[k]) && std::isfinite(at90[k + 1]) && (at90[k] - 9) * (at90[k + 1] - 9) <= 0) {
      const double sy = yields[k] + (9 - at90[k]) / (at90[k + 1] - at90[k]) * (yields[k + 1] - yields[k]);
      needed = format("9 N at theta = 90 deg would need sigma_y of about %.0f MPa", sy / 1e6);
    }
  rep.paragraph(std::string(all_within ? "Setting (c) is within 30 % of both stated measurements. "
                                       : "Setting (c) is not within 30 % of both stated measurements. ") +
                "The text of the reference study states the measured pair strength at 90 and 20 deg only "
                "(Fig. 2b shows the others). Linear between the sweep's points, " + needed + ".");
  rep.check(all_within, "(c) quasi-static at mu = 0.3 within 30 % of the experiment's 37 N (20 deg) and 9 N (90 deg)");
}

}  // namespace

void study_paper_figure(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "6. The pair-strength figure against the reference study");
  rep.paragraph(
      "Pair strength against the crown-leg angle theta, in N and as F / (E l^2), on the quasi-static path (no "
      "mass, no rate) and on the explicit path" +
      std::string(c.quick ? " at the default pull" : " at 0.05 m/s with mass x 10 (v sqrt(m_s) = 0.16)") +
      ", each cell with the largest contact overlap of its run. The experiment holds about 9 N at 90 deg and 37 N "
      "at 20 deg, rising as theta closes and vanishing above 90 deg; the reference study's DEM shows the same "
      "trend, higher with friction. Plastic elbows: every bond's bending is elastic-perfectly-plastic with the "
      "yield moment M_y = sigma_y Z (Z = b h^2 / 4, docs/design.md section 2), sigma_y = 550 MPa, the middle of the 480-650 MPa of hard-drawn low-carbon steel wire (SAE "
      "1008/1018, ASTM A510).");
  std::vector<std::vector<Point>> points, plastic;
  for (const Setting& s : settings(c.quick)) {
    setting_section(c, s, points);
    if (s.key == "c") plastic = points;
    if (c.quick) continue;
    const std::vector<double> th = thetas(false);
    const PairRun& closed = *points.front()[1].quasistatic;
    const PairRun& right = *points[std::find(th.begin(), th.end(), 90.0) - th.begin()][1].quasistatic;
    rep.check(closed.converged() && right.converged() && closed.strength > right.strength,
              s.name + ": at mu = 0.3 the strength rises as theta closes from 90 to 20 deg (" + strength_cell(right) +
                  " to " + strength_cell(closed) + ")");
  }
  if (!plastic.empty()) calibration_section(c, plastic);
}

}  // namespace tangle::validation
