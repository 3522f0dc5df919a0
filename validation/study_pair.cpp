// Sections 1 and 2 of the report: error against run time, and mass independence.
#include <algorithm>
#include <cmath>
#include <limits>

#include "src/io/csv.hpp"
#include "validation/studies.hpp"

namespace tangle::validation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kNoLatch = 0.1;  ///< a pair strength below this [N] (1 % of theta 90's) holds nothing

/// One explicit run of the rate / mass / time-step series.
struct ExplicitSetting {
  double pull_speed;  ///< [m/s] per clamp
  double mass_scale;
  double safety;      ///< fraction of the stable time step
};

/// One quasi-static run of the increment / tolerance series.
struct QuasistaticSetting {
  double max_increment;  ///< over l
  double tolerance;
};

std::vector<ExplicitSetting> explicit_settings(bool quick) {
  if (quick) return {{0.05, 100, 0.5}, {0.02, 30, 0.5}};
  return {{0.05, 100, 0.5}, {0.05, 100, 0.25}, {0.02, 100, 0.5}, {0.05, 10, 0.5},
          {0.02, 30, 0.5},  {0.01, 10, 0.5},   {0.005, 10, 0.5}};
}

/// The last one is the finest: the reference. With friction the finest is 5e-4 / 1e-6 (at
/// 1e-8 Newton creeps on the frictional slide).
std::vector<QuasistaticSetting> quasistatic_settings(bool quick, double mu) {
  if (quick) return {{5e-3, 1e-6}, {1e-3, 1e-8}};
  if (mu > 0) return {{5e-3, 1e-6}, {2e-3, 1e-5}, {2e-3, 1e-6}, {1e-3, 1e-6}, {5e-4, 1e-6}};
  return {{1e-2, 1e-6}, {5e-3, 1e-4}, {5e-3, 1e-6}, {2e-3, 1e-6}, {1e-3, 1e-6}, {5e-4, 1e-8}};
}

/// A pair-test case. normal_stiffness > 0 replaces the scene's (the paper's) K_n: with friction
/// the closed U's (60 and 40 deg) wedge their contacts until the overlap passes
/// solver.max_overlap (0.5 d) before the peak on both paths at K_n = 1e5 N/m, and the
/// strength is compared at K_n = 1e6 N/m (the bonds' k_r ~ 9e7 N/m still sets the time step).
struct Case {
  double theta, mu;
  double normal_stiffness = 0;  ///< [N/m]; 0: the scene's
};

std::vector<Case> cases(bool quick) {
  if (quick) return {{90, 0}};
  return {{90, 0}, {90, 0.3}, {60, 0}, {60, 0.3, 1e6}, {40, 0}, {40, 0.3, 1e6}, {120, 0}, {120, 0.3}};
}

std::string case_name(const Case& k) {
  return format("theta = %g deg, mu = %g", k.theta, k.mu) +
         (k.normal_stiffness > 0 ? format(", K_n = %g N/m", k.normal_stiffness) : std::string());
}
std::string case_file(const std::string& prefix, const Case& k) {
  return format("%s_theta%g_mu%g", prefix.c_str(), k.theta, k.mu) +
         (k.normal_stiffness > 0 ? format("_Kn%g", k.normal_stiffness) : std::string());
}

/// Every run of these studies stops at u/l = 0.2, past the peaks at 60 and 90 deg: at 60 deg B
/// keeps residual contact forces after the peak and is never called released.
std::vector<std::string> study_sets(const Case& k, std::vector<std::string> extra, bool quasistatic = false) {
  extra.insert(extra.begin(), "pair_test.max_extension=0.2");
  if (k.normal_stiffness > 0) extra.insert(extra.begin(), "contact.normal_stiffness=" + format_number(k.normal_stiffness));
  return quasistatic ? quasistatic_sets(k.theta, k.mu, extra) : pair_sets(k.theta, k.mu, extra);
}

std::vector<std::string> explicit_extra(const ExplicitSetting& s) {
  return {"pair_test.pull_speed=" + format_number(s.pull_speed), "solver.mass_scale=" + format_number(s.mass_scale),
          "solver.safety=" + format_number(s.safety)};
}

std::vector<std::string> quasistatic_extra(const QuasistaticSetting& s) {
  std::vector<std::string> e = {"solver.max_increment=" + format_number(s.max_increment),
                                "solver.tolerance=" + format_number(s.tolerance)};
  if (s.max_increment < 1e-3) e.push_back("solver.increment=" + format_number(s.max_increment));
  return e;
}

/// Inertial number of an explicit run: the time a force F takes to move the staple's mass m
/// by a sphere diameter d, sqrt(m d / F), over the time the pull takes for it, d / v.
double inertial_number(const PairRun& run, double staple_mass, double diameter) {
  return run.summary.at("pull_speed_m_s") * std::sqrt(staple_mass / (run.strength * diameter));
}

/// The cheapest run of a path within `level` of the reference (the reference itself excluded).
std::string cheapest(const std::vector<const PairRun*>& runs, const PairRun& ref, double level) {
  double best = HUGE_VAL;
  for (const PairRun* r : runs)
    if (r != &ref && r->converged() && relative_error(r->strength, ref.strength) <= level)
      best = std::min(best, r->wall_seconds);
  return std::isfinite(best) ? seconds(best) + " s" : "not reached";
}

}  // namespace

void study_error_against_time(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "1. Error against run time");
  rep.paragraph(
      "The pair test (docs/design.md §4.1) on both paths: the explicit path over pull rate, mass scaling and time step "
      "(fraction `solver.safety` of the stable step), the quasi-static path over the largest load increment and "
      "the Newton tolerance. The reference is the finest quasi-static run (the last of its series), checked "
      "against the finest explicit run (the smallest inertial number). Error of the strength: |F_max / F_ref - 1|; "
      "RMS error of F(u): the RMS of F - F_ref over the reference's samples up to its peak, over F_ref. "
      "The cheapest run of each path within 10 %, 1 % and 0.1 % of the reference is given (the reference "
      "itself excluded).");
  for (const Case& k : cases(c.quick)) {
    rep.heading(3, case_name(k));
    if (k.normal_stiffness > 0) {
      const PairRun& soft = c.runner.run(study_sets(Case{k.theta, k.mu}, {}, true));
      rep.paragraph("With friction this closed U wedges its contacts: at the scene's K_n (the paper's) the "
                    "overlap passes solver.max_overlap before the peak on both paths (the quasi-static run at the "
                    "default settings: " + run_cell(soft) + "). The case is run at K_n = " +
                    format("%g", k.normal_stiffness) + " N/m.");
    }
    std::vector<const PairRun*> qs, ex;
    for (const QuasistaticSetting& s : quasistatic_settings(c.quick, k.mu))
      qs.push_back(&c.runner.run(study_sets(k, quasistatic_extra(s), true)));
    std::vector<ExplicitSetting> es = explicit_settings(c.quick);
    for (const ExplicitSetting& s : es) ex.push_back(&c.runner.run(study_sets(k, explicit_extra(s))));
    // The finest explicit run: the smallest v sqrt(m) (the inertial number at a given strength).
    std::size_t finest_ex = 0;
    for (std::size_t j = 1; j < es.size(); ++j)
      if (es[j].pull_speed * std::sqrt(es[j].mass_scale) <
          es[finest_ex].pull_speed * std::sqrt(es[finest_ex].mass_scale))
        finest_ex = j;
    const PairRun& qs_ref = *qs.back();
    const PairRun& ex_ref = *ex[finest_ex];
    const bool qs_reference = qs_ref.converged();
    const PairRun* ref = qs_reference ? &qs_ref : (ex_ref.converged() ? &ex_ref : nullptr);
    rep.check(qs_reference, case_name(k) + ": the finest quasi-static run converged (" + run_cell(qs_ref) + ")");
    if (!ref) {
      rep.check(false, case_name(k) + ": no reference: the finest explicit run did not converge either (" +
                           run_cell(ex_ref) + ")");
      continue;
    }
    if (!qs_reference)
      rep.paragraph("The quasi-static reference did not converge: errors below are against the finest explicit run.");
    if (qs_reference && ex_ref.converged() && std::max(qs_ref.strength, ex_ref.strength) < kNoLatch) {
      // An open U (120 deg) does not hold: both strengths are residual forces, not comparable.
      rep.check(true, case_name(k) + format(": neither path holds the staples (quasi-static %.3g N, explicit %.3g N, "
                                            "both below %g N)",
                                            qs_ref.strength, ex_ref.strength, kNoLatch));
    } else if (qs_reference && ex_ref.converged()) {
      const double gap = relative_error(ex_ref.strength, qs_ref.strength);
      rep.check(gap <= 0.02, case_name(k) + format(": finest explicit run (%.4g N) within 2 %% of the quasi-static "
                                                   "reference (%.4g N): %s",
                                                   ex_ref.strength, qs_ref.strength, percent(gap).c_str()));
    }
    std::vector<std::vector<std::string>> rows;
    std::vector<double> wall, ex_err, qs_err, ex_rms, qs_rms;
    auto add = [&](const PairRun& r, const std::string& path, const std::string& setting) {
      const double err = r.converged() ? relative_error(r.strength, ref->strength) : kNaN;
      const double rms = r.converged() ? rms_curve_error(r, *ref) : kNaN;
      rows.push_back({path, setting, run_cell(r), r.converged() ? format("%.4f", r.u_peak_over_l) : "-",
                      &r == ref ? "reference" : percent(err), &r == ref ? "reference" : percent(rms),
                      seconds(r.wall_seconds)});
      if (&r == ref || !r.converged()) return;
      const bool explicit_path = path == "explicit";
      wall.push_back(r.wall_seconds);
      ex_err.push_back(explicit_path ? std::max(err, 1e-6) : kNaN);
      ex_rms.push_back(explicit_path ? std::max(rms, 1e-6) : kNaN);
      qs_err.push_back(explicit_path ? kNaN : std::max(err, 1e-6));
      qs_rms.push_back(explicit_path ? kNaN : std::max(rms, 1e-6));
    };
    for (std::size_t j = 0; j < es.size(); ++j)
      add(*ex[j], "explicit",
          format("v = %g m/s, mass x %g, dt = %g dt_stable", es[j].pull_speed, es[j].mass_scale, es[j].safety));
    const std::vector<QuasistaticSetting> qsets = quasistatic_settings(c.quick, k.mu);
    for (std::size_t j = 0; j < qsets.size(); ++j)
      add(*qs[j], "quasi-static", format("max increment %g l, tolerance %g", qsets[j].max_increment, qsets[j].tolerance));
    rep.table({"path", "setting", "strength", "u/l at peak", "strength error", "RMS F(u) error", "wall [s]"}, rows);
    std::vector<std::vector<std::string>> cheaper;
    for (double level : {0.1, 0.01, 0.001})
      cheaper.push_back({percent(level), cheapest(ex, *ref, level), cheapest(qs, *ref, level)});
    rep.table({"within", "explicit: cheapest run", "quasi-static: cheapest run"}, cheaper);
    if (!c.quick) {
      // The two nonlinear solvers on the same increments: KINSOL re-solves each of Newton's from
      // its start (solver.cross_check). Tolerance and friction tolerance 1e-8: the pair force of an
      // equilibrium is resolved to about the residual summed over a body's spheres (a few 1e-6 N
      // here, 45 N x 1e-8 each), and the lag to mu |dF_n| <= 1e-8 x 45 N.
      const PairRun& checked = c.runner.run(study_sets(
          k, {"solver.tolerance=1e-8", "solver.friction_tolerance=1e-8", "solver.cross_check=true"}, true));
      if (!checked.converged()) {
        rep.check(false, case_name(k) + ": newton and kinsol on the same increments: the run did not converge (" +
                             run_cell(checked) + ")");
      } else {
        const bool peak_compared = checked.summary.at("cross_check_peak_compared") > 0;
        const double kinsol = checked.summary.at("cross_check_strength_N");
        const double gap = peak_compared ? relative_error(kinsol, checked.strength) : kNaN;
        const double stable_gap = checked.summary.at("cross_check_max_gap_stable_N") / checked.strength;
        const double any_gap = checked.summary.at("cross_check_max_gap_N") / checked.strength;
        // The largest gap over the increments is information: where the state is barely held (a
        // body loose before it is loaded, or after a snap) or marginally unstable (an equilibrium
        // that is not unique) a residual-level force moves it far, and the pair force with it. So
        // are the increments where KINSOL's lag does not settle to 1e-8 within 20 solves (a
        // KINSOL run retries those smaller).
        const std::string text = format(
            ": newton and kinsol give the same strength to 1e-6 on the same increments (kinsol re-solves each of "
            "newton's %d from its start, tolerance and friction tolerance 1e-8; the strength is kinsol's pair "
            "force at newton's peak increment): newton %.8g N, kinsol %s, %s; largest pair-force gap of an "
            "increment %.2g of the strength at a stable equilibrium, %.2g with the marginally unstable ones; %d "
            "increments where kinsol found no equilibrium, %d proximal steps it left to the Newton minimiser",
            static_cast<int>(checked.summary.at("cross_checked_increments")), checked.strength,
            peak_compared ? format("%.8g N", kinsol).c_str() : "no equilibrium there",
            peak_compared ? format("%.2g", gap).c_str() : "-", stable_gap, any_gap,
            static_cast<int>(checked.summary.at("cross_check_misses")),
            static_cast<int>(checked.summary.at("kinsol_fallbacks")));
        if (peak_compared && std::max(checked.strength, kinsol) < kNoLatch)
          rep.check(true, case_name(k) + format(": neither nonlinear solver holds the staples on the same increments "
                                                "(newton %.3g N, kinsol %.3g N, both below %g N)",
                                                checked.strength, kinsol, kNoLatch));
        else
          rep.check(peak_compared && gap <= 1e-6, case_name(k) + text);
      }
      // Each on its own increments (tolerance 1e-7): an increment one solver converges and the
      // other retries smaller parts the two paths, and past a fold or a snap the strength is as
      // sensitive to that as Newton is to its own tolerance (a second Newton run at 5e-8).
      const PairRun& newton = c.runner.run(study_sets(k, {"solver.tolerance=1e-7"}, true));
      const PairRun& kinsol =
          c.runner.run(study_sets(k, {"solver.tolerance=1e-7", "solver.nonlinear=kinsol"}, true));
      const PairRun& tighter = c.runner.run(study_sets(k, {"solver.tolerance=5e-8"}, true));
      const bool all = newton.converged() && kinsol.converged() && tighter.converged();
      const bool held = std::max({newton.strength, kinsol.strength, tighter.strength}) >= kNoLatch;
      const std::string own = "Each solver on its own increments (tolerance 1e-7): newton " + run_cell(newton) +
                              ", kinsol " + run_cell(kinsol);
      if (!all)
        rep.paragraph(own + " (newton at 5e-8: " + run_cell(tighter) + "; not all converged).");
      else if (!held)
        rep.paragraph(own + format("; newton at tolerance 5e-8: %s (all below %g N: nothing is held).",
                                   run_cell(tighter).c_str(), kNoLatch));
      else
        rep.paragraph(own + format(", %.2g apart; newton at tolerance 5e-8: %s, %.2g from newton at 1e-7.",
                                   relative_error(kinsol.strength, newton.strength), run_cell(tighter).c_str(),
                                   relative_error(tighter.strength, newton.strength)));
    }
    c.plot(case_file("error_time", k), {"wall_s", "explicit strength", "quasi-static strength", "explicit RMS F(u)",
                                        "quasi-static RMS F(u)"},
           {wall, ex_err, qs_err, ex_rms, qs_rms}, "Error against run time, " + case_name(k), "wall time [s]",
           "relative error", true, true, true);
  }
}

void study_mass_independence(StudyContext& c) {
  Report& rep = c.report;
  rep.heading(2, "2. Mass independence");
  rep.paragraph(
      "The explicit peak force against the inertial number I = v sqrt(m / (F d)) (v the clamp speed, m the "
      "staple's scaled mass, F its peak force, d the sphere diameter: the time the force takes to move the staple "
      "by d over the time the pull takes for it). As I falls the explicit peak must approach the quasi-static "
      "strength, which has no mass and no rate.");
  const std::vector<Case> mass_cases = c.quick ? std::vector<Case>{{90, 0}} : std::vector<Case>{{90, 0}, {90, 0.3}};
  for (const Case& k : mass_cases) {
    rep.heading(3, case_name(k));
    const PairRun& qs =
        c.runner.run(study_sets(k, quasistatic_extra(quasistatic_settings(c.quick, k.mu).back()), true));
    struct Point {
      double inertial, strength, wall;
      ExplicitSetting setting;
    };
    std::vector<Point> points;
    std::vector<std::vector<std::string>> rows;
    for (const ExplicitSetting& s : explicit_settings(c.quick)) {
      if (s.safety != 0.5) continue;  // the time-step variation is part of section 3
      const PairRun& r = c.runner.run(study_sets(k, explicit_extra(s)));
      if (!r.converged()) {
        rows.push_back({format("%g", s.pull_speed), format("%g", s.mass_scale), "-", run_cell(r), "-", seconds(r.wall_seconds)});
        continue;
      }
      const PairRunner::Staple staple = PairRunner::staple(study_sets(k, explicit_extra(s)));
      points.push_back({inertial_number(r, staple.mass, staple.diameter), r.strength, r.wall_seconds, s});
    }
    std::sort(points.begin(), points.end(), [](const Point& a, const Point& b) { return a.inertial > b.inertial; });
    std::vector<double> xs, ys, ref;
    for (const Point& p : points) {
      rows.push_back({format("%g", p.setting.pull_speed), format("%g", p.setting.mass_scale), format("%.3g", p.inertial),
                      format("%.4g N", p.strength), qs.converged() ? percent(relative_error(p.strength, qs.strength)) : "-",
                      seconds(p.wall)});
      xs.push_back(p.inertial);
      ys.push_back(p.strength);
      ref.push_back(qs.converged() ? qs.strength : kNaN);
    }
    rep.table({"v [m/s]", "mass scale", "inertial number I", "explicit peak", "from quasi-static", "wall [s]"}, rows);
    rep.paragraph("Quasi-static strength: " + run_cell(qs) + ".");
    if (!qs.converged() || points.size() < 2) {
      rep.check(false, case_name(k) + ": mass independence needs the quasi-static strength and two explicit peaks");
      continue;
    }
    // Monotone approach, allowing 0.3 % of scatter between neighbouring inertial numbers.
    bool approaches = true;
    for (std::size_t j = 1; j < points.size(); ++j)
      approaches = approaches && relative_error(points[j].strength, qs.strength) <=
                                     relative_error(points[j - 1].strength, qs.strength) + 0.003;
    rep.check(approaches, case_name(k) + ": the explicit peak approaches the quasi-static strength as I falls "
                                         "(within 0.3 % scatter between neighbours)");
    const double last = relative_error(points.back().strength, qs.strength);
    rep.check(last <= 0.02, case_name(k) + format(": at the smallest I = %.3g the explicit peak is within 2 %% of the "
                                                  "quasi-static strength: %s",
                                                  points.back().inertial, percent(last).c_str()));
    c.plot(case_file("mass", k), {"inertial_number", "explicit peak [N]", "quasi-static [N]"}, {xs, ys, ref},
           "Peak force against the inertial number, " + case_name(k), "inertial number I", "force [N]", true, false,
           false);
  }
}

}  // namespace tangle::validation
