// The pair-strength protocol on the quasi-static path: outputs, option checks, failure with a
// diagnosis; quick validation (label validation) and the full study (label long).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "protocols/run.hpp"
#include "src/core/errors.hpp"
#include "protocols/scene.hpp"
#include "tests/app/csv_table.hpp"
#include "tests/app/pair_reference.hpp"
#include "validation/arch_study.hpp"

namespace tangle {
namespace {

using test::read_csv;
using test::Table;

bool all_finite(const Table& t) {
  for (const auto& row : t)
    for (const auto& [k, v] : row)
      if (!std::isfinite(v)) return false;
  return true;
}

std::string out_dir(const std::string& name) {
  const std::string out = (std::filesystem::temp_directory_path() / ("tangle_test_" + name)).string();
  std::filesystem::remove_all(out);
  return out;
}

/// The pair scene on the quasi-static path (or, with quasistatic = false, the scene's explicit one).
SceneSpec pair_scene(std::vector<std::string> overrides, bool quasistatic = true) {
  overrides.insert(overrides.begin(), {"output.vtk=false", "output.plots=false"});
  if (quasistatic) overrides.insert(overrides.begin(), "solver.kind=\"quasistatic\"");
  return load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml", overrides);
}

/// Runs the pair test; returns its summary row.
std::map<std::string, double> run_pair(const std::vector<std::string>& overrides, const std::string& name,
                                       bool quasistatic = true) {
  const std::string out = out_dir(name);
  EXPECT_EQ(run_job(pair_scene(overrides, quasistatic), out), 0);
  const Table summary = read_csv(out + "/pair_summary.csv");
  EXPECT_EQ(summary.size(), 1u);
  return summary.empty() ? std::map<std::string, double>{} : summary[0];
}

TEST(PairQuasistatic, FrictionlessRunRisesPeaksReleasesWithAllOutputs) {
  const std::string out = out_dir("pair_qs_mu0");
  ASSERT_EQ(run_job(pair_scene({"contact.friction=0.0"}), out), 0);
  const Table series = read_csv(out + "/pair_force.csv");
  const Table summary = read_csv(out + "/pair_summary.csv");
  const Table increments = read_csv(out + "/increments.csv");
  ASSERT_EQ(summary.size(), 1u);
  ASSERT_GT(series.size(), 20u);
  EXPECT_EQ(increments.size() + 1, series.size());  // one row per increment plus the start
  EXPECT_TRUE(all_finite(series));
  EXPECT_TRUE(all_finite(increments));
  // The strength recorded for this case (data/pair_strength_reference.csv, a regression value
  // held to 1e-9 by PairReference), within 1e-3: a change of the physics, not of rounding.
  const double peak = summary[0].at("strength_N");
  const test::ReferenceCase recorded = test::recorded_case("quasistatic", "newton", "90", "0");
  EXPECT_NEAR(peak / recorded.strength, 1.0, 1e-3);
  EXPECT_NEAR(summary[0].at("u_at_peak_over_l") / recorded.u_at_peak, 1.0, 1e-3);
  EXPECT_EQ(summary[0].at("released"), 1.0);
  EXPECT_NEAR(series.front().at("force_N"), 0.0, 1e-6 * peak);
  EXPECT_LT(std::abs(series.back().at("force_N")), 1e-3 * peak);
  EXPECT_GE(summary[0].at("limit_point_snaps"), 1.0);
  for (const auto& row : increments) {
    EXPECT_EQ(row.at("stable"), 1.0);
    EXPECT_LE(row.at("residual"), 1e-6);
    EXPECT_GE(row.at("iterations"), 0.0);
  }
  EXPECT_TRUE(std::filesystem::exists(out + "/contacts_at_peak.csv"));
}

// Every refused try of an increment is counted once, by its cause: per increment the causes
// add up to the tries beyond the accepted one, and the summary is the sum over the increments.
// The limit point of the frictionless pair is bracketed by refused jumps; solves cut to six
// iterations are refused for not converging.
TEST(PairQuasistatic, RefusedTriesAreCountedByCause) {
  const char* causes[] = {"no_convergence", "friction_lag", "jump", "slide", "unstable", "neighbour_list"};
  for (const char* iterations : {"50", "6"}) {
    SCOPED_TRACE(std::string("max_iterations ") + iterations);
    const std::string out = out_dir(std::string("pair_qs_retries_") + iterations);
    ASSERT_EQ(run_job(pair_scene({"contact.friction=0.0", std::string("solver.max_iterations=") + iterations}), out), 0);
    const Table increments = read_csv(out + "/increments.csv");
    const Table summary = read_csv(out + "/pair_summary.csv");
    ASSERT_EQ(summary.size(), 1u);
    std::map<std::string, double> sums;
    double retry_iterations = 0;
    for (const auto& row : increments) {
      double refused = 0;
      for (const char* c : causes) {
        refused += row.at(std::string("retries_") + c);
        sums[c] += row.at(std::string("retries_") + c);
      }
      EXPECT_EQ(refused, row.at("attempts") - 1) << "increment " << row.at("increment");
      retry_iterations += row.at("retry_iterations");
    }
    for (const char* c : causes) EXPECT_EQ(summary[0].at(std::string("retries_") + c), sums[c]) << c;
    EXPECT_EQ(summary[0].at("retry_iterations"), retry_iterations);
    EXPECT_GE(sums["jump"], 1.0);
    EXPECT_EQ(sums["friction_lag"] + sums["slide"], 0.0) << "no friction, no lag and no slide";
    if (std::string(iterations) == "6") {
      EXPECT_GT(sums["no_convergence"], 0.0);
    }
  }
}

TEST(PairQuasistatic, OptionsAreValidatedNamingTheKey) {
  try {
    pair_scene({"solver.min_increment=0.01"});
    FAIL() << "min_increment above increment accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.min_increment"), std::string::npos) << e.what();
  }
  try {
    pair_scene({"solver.friction_iterations=0"});
    FAIL() << "friction_iterations = 0 accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.friction_iterations"), std::string::npos) << e.what();
  }
  try {
    pair_scene({"solver.nonlinear=\"broyden\""});
    FAIL() << "unknown nonlinear solver accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.nonlinear"), std::string::npos) << e.what();
  }
  // Quasi-static keys do not apply to the explicit path.
  EXPECT_THROW(load_scene_file(std::string(TANGLE_SOURCE_DIR) + "/configs/pair_strength.toml", {"solver.increment=1e-3"}),
               InputError);
  QuasiStaticOptions o;
  o.increment = 1e-6;
  o.min_increment = 1e-7;
  o.max_increment = 1e-5;
  o.tolerance = -1;
  try {
    o.validate();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.tolerance"), std::string::npos);
  }
}

TEST(PairQuasistatic, FailureAtTheFloorStopsWithADiagnosisAndKeepsTheSeries) {
  const std::string out = out_dir("pair_qs_fail");
  // One Newton iteration per solve and no room to halve: the first loaded increment fails.
  const SceneSpec scene = pair_scene({"contact.friction=0.0", "solver.max_iterations=1", "solver.increment=2e-3",
                                      "solver.min_increment=2e-3", "solver.max_increment=2e-3"});
  try {
    run_job(scene, out);
    FAIL() << "the run did not fail";
  } catch (const InvariantError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("solver.min_increment"), std::string::npos) << what;
    EXPECT_NE(what.find("particle"), std::string::npos) << what;  // the dofs that dominate
  }
  const Table series = read_csv(out + "/pair_force.csv");
  ASSERT_GE(series.size(), 1u);
  EXPECT_TRUE(all_finite(series));
  EXPECT_TRUE(std::filesystem::exists(out + "/increments.csv"));
}

// ---- quick validation (ctest label: validation) ------------------------------------------

validation::ArchResult arch_fixed(double step_over_h, QuasiStaticOptions::Nonlinear nonlinear) {
  validation::ArchOptions o = validation::fixed_increment_arch(step_over_h);
  o.nonlinear = nonlinear;
  return validation::run_arch(o);
}

// Von Mises truss of bonded spheres past its limit point (docs/design.md §7): the limit load converges
// with the increment (continuation reference: the finest fixed increment, h/400), the run goes
// past the limit point, through the falling part, to the far stable branch, and the work of
// the drive equals the stored energy (no NaN, every state stable under displacement control).
TEST(ValidationArch, LimitLoadConvergesAndTheRunReachesTheFarBranch) {
  using N = QuasiStaticOptions::Nonlinear;
  const validation::ArchResult coarse = arch_fixed(1.0 / 25, N::Newton);
  const validation::ArchResult fine = arch_fixed(1.0 / 100, N::Newton);
  const validation::ArchResult ref = arch_fixed(1.0 / 400, N::Newton);
  const validation::ArchResult adaptive = validation::run_arch(validation::ArchOptions{});
  const double e_coarse = std::abs(coarse.limit_load / ref.limit_load - 1);
  const double e_fine = std::abs(fine.limit_load / ref.limit_load - 1);
  std::printf("truss limit load: h/25 %.8g N, h/100 %.8g N, h/400 %.8g N (reference), adaptive %.8g N "
              "(%ld increments, %.3g s); errors %.2e, %.2e\n",
              coarse.limit_load, fine.limit_load, ref.limit_load, adaptive.limit_load, adaptive.increments,
              adaptive.wall_seconds, e_coarse, e_fine);
  EXPECT_GT(ref.limit_load, 0);
  EXPECT_LT(e_fine, 1e-3);
  EXPECT_LE(e_fine, e_coarse + 1e-12);
  EXPECT_LT(std::abs(adaptive.limit_load / ref.limit_load - 1), 5e-3);
  for (const validation::ArchResult* r : {&coarse, &fine, &ref, &adaptive}) {
    EXPECT_LT(r->min_force, 0.6 * r->limit_load);   // past the limit point the force falls
    EXPECT_GT(r->final_force, r->limit_load);        // and rises again on the far stable branch
    EXPECT_GT(r->w_at_limit, 0.2 * validation::ArchOptions{}.rise);
    EXPECT_LT(r->work_error, 1e-3);
    EXPECT_TRUE(r->all_stable);
    for (double f : r->force) EXPECT_TRUE(std::isfinite(f));
  }
  const std::string out = out_dir("arch");
  std::filesystem::create_directories(out);
  validation::write_arch_csv(ref, validation::ArchOptions{}, out + "/truss_force.csv");
}

// The two nonlinear solvers on the same residual and Jacobian give the same limit load.
TEST(ValidationArch, NewtonAndKinsolGiveTheSameLimitLoad) {
  using N = QuasiStaticOptions::Nonlinear;
  const validation::ArchResult newton = arch_fixed(1.0 / 100, N::Newton);
  const validation::ArchResult kinsol = arch_fixed(1.0 / 100, N::Kinsol);
  std::printf("truss limit load: newton %.12g N, kinsol %.12g N\n", newton.limit_load, kinsol.limit_load);
  EXPECT_NEAR(kinsol.limit_load / newton.limit_load, 1.0, 1e-6);
  EXPECT_NEAR(kinsol.final_force / newton.final_force, 1.0, 1e-6);
}

// Quasi-static against the explicit path on the frictionless pair at theta = 90 (the default,
// fast explicit pull): the same strength within 10 %.
TEST(ValidationPair, QuasistaticAndExplicitStrengthAgreeFrictionless) {
  const auto qs = run_pair({"contact.friction=0.0"}, "pair_qs_vs_ex_qs");
  const auto ex = run_pair({"contact.friction=0.0"}, "pair_qs_vs_ex_ex", false);
  std::printf("pair strength, theta 90, mu 0: quasi-static %.6g N (%.3g s), explicit %.6g N (%.3g s)\n",
              qs.at("strength_N"), qs.at("wall_time_s"), ex.at("strength_N"), ex.at("wall_time_s"));
  EXPECT_NEAR(qs.at("strength_N") / ex.at("strength_N"), 1.0, 0.1);
}

// The pair test on a Z staple (legs a quarter turn apart, the optimum of the Z shapes): all
// three staples take the same orientation, B is released on both paths, and the two paths
// agree on the strength within 10 %.
TEST(ValidationPair, QuarterTwistedZStapleLatchesAndBothPathsAgree) {
  const std::vector<std::string> z = {"shapes.staple.kind=\"z_staple\"", "shapes.staple.twist=90.0"};
  const auto qs = run_pair(z, "pair_z_qs");
  const auto ex = run_pair(z, "pair_z_ex", false);
  std::printf("Z staple pair strength, theta 90, twist 90, mu 0.3: quasi-static %.6g N, explicit %.6g N\n",
              qs.at("strength_N"), ex.at("strength_N"));
  EXPECT_EQ(qs.at("released"), 1.0);
  EXPECT_EQ(ex.at("released"), 1.0);
  EXPECT_GT(ex.at("strength_N"), 1.0);
  EXPECT_NEAR(qs.at("strength_N") / ex.at("strength_N"), 1.0, 0.1);
}

// Before B's legs are loaded B is held by contacts at the residual level; the proximal steps
// select the same equilibria for both nonlinear solvers, so the strengths agree.
TEST(ValidationPair, NewtonAndKinsolGiveTheSameStrengthFrictionless) {
  const auto newton = run_pair({"contact.friction=0.0"}, "pair_newton");
  const auto kinsol = run_pair({"contact.friction=0.0", "solver.nonlinear=\"kinsol\""}, "pair_kinsol");
  std::printf("pair strength, theta 90, mu 0: newton %.8g N at u/l %.6g, kinsol %.8g N at u/l %.6g\n",
              newton.at("strength_N"), newton.at("u_at_peak_over_l"), kinsol.at("strength_N"),
              kinsol.at("u_at_peak_over_l"));
  // The peak is resolved to the tolerance times the force scale, about 5e-6 of it.
  EXPECT_NEAR(kinsol.at("strength_N") / newton.at("strength_N"), 1.0, 1e-5);
}

// solver.cross_check: KINSOL re-solves each Newton increment from its start, friction lag
// included, and is rolled back. The Newton path must be the one taken without the check, and
// KINSOL's equilibrium at the peak increment must give the same strength: at tolerance and
// friction tolerance 1e-8 the pair force is resolved to a few 1e-6 N; a lag that tight takes
// more solves than the default allows. (Each solver on its own increments need not agree as
// closely: near a fold one can jump an increment before the other.)
TEST(ValidationPair, CrossCheckGivesKinsolsStrengthOnNewtonsIncrements) {
  const std::vector<std::string> sets = {"shapes.staple.theta=120.0", "pair_test.max_extension=0.03",
                                         "solver.tolerance=1e-8", "solver.friction_tolerance=1e-8",
                                         "solver.friction_iterations=20"};
  std::vector<std::string> checked_sets = sets;
  checked_sets.push_back("solver.cross_check=true");
  const auto plain = run_pair(sets, "pair_cross_plain");
  const auto checked = run_pair(checked_sets, "pair_cross_checked");
  std::printf("pair strength, theta 120, mu 0.3: newton %.10g N, kinsol at its increment %.10g N; "
              "%g of %g increments compared, largest gap %.3g N\n",
              checked.at("strength_N"), checked.at("cross_check_strength_N"), checked.at("cross_checked_increments"),
              checked.at("increments"), checked.at("cross_check_max_gap_N"));
  EXPECT_EQ(checked.at("strength_N"), plain.at("strength_N"));  // the check leaves the path alone
  EXPECT_EQ(checked.at("iterations"), plain.at("iterations"));
  EXPECT_EQ(plain.count("cross_check_strength_N"), 0u);
  ASSERT_EQ(checked.at("cross_check_peak_compared"), 1.0);
  EXPECT_NEAR(checked.at("cross_check_strength_N") / checked.at("strength_N"), 1.0, 1e-6);
  EXPECT_EQ(checked.at("cross_check_misses"), 0.0);
  EXPECT_EQ(checked.at("cross_checked_increments"), checked.at("increments") - checked.at("limit_point_snaps"));
}

// At theta = 40 the frictionless pair snaps three times before its peak, and which branch
// each snap ends on decides the strength. A snap relaxes along the overdamped path in short
// steps; a step that ran off to a far minimum (under the negative curvature next to the limit
// point) released B at the third snap at the default increment: 9.09 N against 13.29 N at
// 0.01 l (explicit 13.45 N at its slowest rate).
TEST(ValidationPair, SnapsEndOnTheSameBranchAtEveryIncrementTheta40Frictionless) {
  const auto fine = run_pair({"contact.friction=0.0", "shapes.staple.theta=40.0"}, "pair_theta40_default");
  const auto coarse =
      run_pair({"contact.friction=0.0", "shapes.staple.theta=40.0", "solver.max_increment=0.01"}, "pair_theta40_coarse");
  std::printf("pair strength, theta 40, mu 0: %.6g N at the default increment, %.6g N at 0.01 l\n",
              fine.at("strength_N"), coarse.at("strength_N"));
  EXPECT_NEAR(fine.at("strength_N") / coarse.at("strength_N"), 1.0, 0.01);
}

// With mu = 1 a contact of B carries its Coulomb cap through the relaxation of a snap. Each
// commit leaves the spring short of the load by up to smoothing/4 of the cap; the relaxation
// must find it balanced rather than creep in ever smaller steps (docs/design.md §6.3) and run
// through the peak. Against the explicit path at the default (fast) pull, within 10 %.
TEST(ValidationPair, StrongFrictionRunsThroughThePeakAndReleasesB) {
  const auto qs = run_pair({"contact.friction=1.0"}, "pair_mu1_qs");
  const auto ex = run_pair({"contact.friction=1.0"}, "pair_mu1_ex", false);
  std::printf("pair strength, theta 90, mu 1: quasi-static %.6g N at u/l %.4g (%.3g s), explicit %.6g N\n",
              qs.at("strength_N"), qs.at("u_at_peak_over_l"), qs.at("wall_time_s"), ex.at("strength_N"));
  EXPECT_EQ(qs.at("released"), 1.0);
  EXPECT_NEAR(qs.at("strength_N") / ex.at("strength_N"), 1.0, 0.1);
}

// At theta = 120 (an open U) B's first contacts lie 12 deg off the pull axis, inside the
// friction cone (16.7 deg at mu = 0.3): friction holds B and the U is caught. This needs the
// lag of a newly closing contact taken in the predicted state, not from F_n = 0 (a first solve
// without friction there lets B slide out of the cone), whether or not the minimisation starts
// there (solver.predictor); and the trial spring in the start's tangent plane, without the
// bias of the turning projection (docs/design.md §3.2 b, §6.2).
TEST(ValidationPair, FrictionCatchesTheOpenU) {
  const std::vector<std::string> open_u = {"shapes.staple.theta=120.0", "pair_test.max_extension=0.04"};
  const auto qs_default = run_pair(open_u, "pair_theta120_qs_default");
  std::vector<std::string> fine = open_u;
  fine.insert(fine.end(), {"solver.increment=5e-4", "solver.max_increment=5e-4"});
  std::vector<std::string> plain_start = fine;
  plain_start.push_back("solver.predictor=false");
  const auto qs = run_pair(fine, "pair_theta120_qs");
  const auto qs_plain = run_pair(plain_start, "pair_theta120_qs_plain");
  const auto ex = run_pair(open_u, "pair_theta120_ex", false);
  std::printf("pair strength, theta 120, mu 0.3: quasi-static %.6g N at u/l %.4g (%.6g N without the predictor), "
              "explicit %.6g N at u/l %.4g\n",
              qs.at("strength_N"), qs.at("u_at_peak_over_l"), qs_plain.at("strength_N"), ex.at("strength_N"),
              ex.at("u_at_peak_over_l"));
  std::printf("  at the default increment: %.6g N\n", qs_default.at("strength_N"));
  EXPECT_NEAR(qs.at("strength_N") / ex.at("strength_N"), 1.0, 0.03);
  EXPECT_NEAR(qs_plain.at("strength_N") / ex.at("strength_N"), 1.0, 0.03);
  EXPECT_NEAR(qs_default.at("strength_N") / ex.at("strength_N"), 1.0, 0.03);
}

// ---- full study (ctest label: long) --------------------------------------------------------

// Explicit pulls at decreasing inertial number I ~ v sqrt(m) (clamp speed v, mass scale m) against
// the quasi-static strength, which has neither, at theta = 90 and mu in {0, 0.3}, and Newton
// against KINSOL. Every run must succeed. At the smallest I the explicit peak is within 2 % of
// the quasi-static strength and closer than at the largest; frictionless, the error falls at
// every step in I (with friction the explicit peak scatters by a few per cent between
// neighbouring I, a finding of the validation report). Newton and KINSOL agree to their
// resolution of the peak without friction, to 1 % with it (each on its own increments). Writes
// validation_pair_study.csv in the temporary directory.
TEST(LongPairStudy, ExplicitConvergesTowardQuasistatic) {
  const std::string table = (std::filesystem::temp_directory_path() / "validation_pair_study.csv").string();
  std::ofstream csv(table);
  csv << "mu,path,pull_speed_m_s,mass_scale,strength_N,u_at_peak_over_l,wall_time_s\n";
  const std::vector<std::pair<const char*, const char*>> rate_and_mass = {
      {"0.05", "100.0"}, {"0.02", "30.0"}, {"0.01", "10.0"}, {"0.005", "10.0"}};
  for (const char* mu : {"0.0", "0.3"}) {
    SCOPED_TRACE(std::string("mu = ") + mu);
    const std::string m = std::string("contact.friction=") + mu;
    std::map<std::string, double> quasistatic;
    for (const char* nl : {"newton", "kinsol"}) {
      const auto s = run_pair({m, std::string("solver.nonlinear=\"") + nl + "\""}, std::string("long_qs_") + nl + mu);
      ASSERT_EQ(s.count("strength_N"), 1u) << nl;
      quasistatic[nl] = s.at("strength_N");
      csv << mu << ",quasistatic-" << nl << ",0,0," << s.at("strength_N") << "," << s.at("u_at_peak_over_l") << ","
          << s.at("wall_time_s") << "\n";
    }
    const bool frictionless = std::string(mu) == "0.0";
    EXPECT_NEAR(quasistatic["kinsol"] / quasistatic["newton"], 1.0, frictionless ? 1e-5 : 1e-2);
    std::vector<double> error;
    for (const auto& [v, ms] : rate_and_mass) {
      const auto s = run_pair({m, std::string("pair_test.pull_speed=") + v, std::string("solver.mass_scale=") + ms},
                              std::string("long_ex_") + mu + "_" + v + "_" + ms, false);
      ASSERT_EQ(s.count("strength_N"), 1u) << v << " m/s, mass x " << ms;
      error.push_back(std::abs(s.at("strength_N") / quasistatic["newton"] - 1));
      csv << mu << ",explicit," << v << "," << ms << "," << s.at("strength_N") << "," << s.at("u_at_peak_over_l")
          << "," << s.at("wall_time_s") << "\n";
    }
    EXPECT_LT(error.back(), 0.02);
    EXPECT_LT(error.back(), error.front());
    if (frictionless) {
      for (std::size_t k = 1; k < error.size(); ++k) EXPECT_LT(error[k], error[k - 1]) << rate_and_mass[k].first;
    }
  }
  csv.close();
  std::ifstream in(table);
  std::printf("%s\n", std::string(std::istreambuf_iterator<char>(in), {}).c_str());
}

}  // namespace
}  // namespace tangle
