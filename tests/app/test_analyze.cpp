// `tangle analyze` on a small bundle run, through the built binary: its tables against the
// run's states table and against figures computed here from the per-staple table, the chain
// classes against the neighbouring states, the snapshots' fields, the choice of states by
// strain, a sweep folder, and bad input refused with exit code 2 naming what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "src/io/csv.hpp"
#include "src/io/process.hpp"
#include "src/scene/default_scene.hpp"
#include "tests/app/bundle_scenes.hpp"

namespace tangle {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kStaples = 12;

std::string fresh_dir(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / ("tangle_analyze_" + name)).string();
  fs::remove_all(dir);
  return dir;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Runs the tangle binary; its console goes to `console`.
int tangle_command(std::vector<std::string> args, const std::string& console) {
  args.insert(args.begin(), TANGLE_EXECUTABLE);
  return wait_process(start_process(args, console), 300).exit_code;
}

/// The folder of the small pile's run, with a state every 0.05 of strain up to 0.2.
std::string bundle_run_folder() { return (fs::temp_directory_path() / "tangle_analyze_run").string(); }

/// Runs the small pile into bundle_run_folder(), afresh.
void run_small_pile() {
  const std::string scene = fresh_dir("scene") + ".toml", run = bundle_run_folder();
  fs::remove_all(run);
  { std::ofstream(scene) << kSmallPile; }
  ASSERT_EQ(tangle_command({"run", scene, "--out", run, "--set", "bundle_test.max_strain=0.2", "--set",
                            "bundle_test.snapshot_strain=0.05"},
                           run + ".log"),
            0)
      << read_text(run + ".log");
}

/// The small pile's run folder: made by AnalyzeSetup (ctest runs it first, as the fixture of
/// the Analyze tests), or here when a test runs alone.
const std::string& bundle_run() {
  static const std::string dir = [] {
    if (!fs::exists(bundle_run_folder() + "/bundle_summary.csv")) run_small_pile();
    return bundle_run_folder();
  }();
  return dir;
}

/// `tangle analyze RUN --out OUT [args]`, expected to succeed; returns OUT, a folder of the
/// running test's own (tests run in parallel).
std::string analysed(const std::string& name, std::vector<std::string> args) {
  const std::string out = fresh_dir(std::string(testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name);
  args.insert(args.begin(), {"analyze", bundle_run(), "--out", out});
  EXPECT_EQ(tangle_command(args, out + ".log"), 0) << read_text(out + ".log");
  return out;
}

/// The analysis of every state, made once per test process.
const std::string& full_analysis() {
  static const std::string out = analysed("all", {});
  return out;
}

/// The rows of staples.csv of one state.
struct StapleRows {
  std::vector<double> T, F;
  std::vector<int> chain;
  std::vector<std::string> cls;
};

std::map<std::string, StapleRows> read_staples(const std::string& path) {
  const CsvRows t = read_csv(path);
  std::map<std::string, StapleRows> by_state;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    StapleRows& s = by_state[t.rows[r][t.column("state")]];
    EXPECT_EQ(t.number(r, "staple"), double(s.T.size()));
    s.T.push_back(t.number(r, "T"));
    s.F.push_back(t.number(r, "F_N"));
    s.chain.push_back(static_cast<int>(t.number(r, "chain")));
    s.cls.push_back(t.rows[r][t.column("class")]);
  }
  return by_state;
}

/// The fewest of the most loaded staples whose tensile forces sum to the share of the total.
std::size_t carrying(std::vector<double> force, double share) {
  for (double& f : force) f = std::max(f, 0.0);
  std::sort(force.rbegin(), force.rend());
  const double total = std::accumulate(force.begin(), force.end(), 0.0);
  double carried = 0;
  std::size_t k = 0;
  while (k < force.size() && force[k] > 0 && carried < share * total * (1 - 1e-12)) carried += force[k++];
  return k;
}

/// The numbers of the DataArray named `name` of a snapshot.
std::vector<double> point_field(const std::string& xml, const std::string& name) {
  const std::size_t tag = xml.find("Name=\"" + name + "\"");
  if (tag == std::string::npos) ADD_FAILURE() << "no field " << name;
  if (tag == std::string::npos) return {};
  const std::size_t begin = xml.find('>', tag) + 1;
  std::istringstream in(xml.substr(begin, xml.find('<', begin) - begin));
  std::vector<double> values;
  for (double v; in >> v;) values.push_back(v);
  return values;
}

TEST(AnalyzeSetup, SmallPileRuns) { run_small_pile(); }

TEST(Analyze, RowsAreTheRunsStatesAndAgreeWithTheStapleTable) {
  const std::string out = full_analysis();
  const CsvRows states = read_csv(bundle_run() + "/bundle_states.csv");
  const CsvRows summary = read_csv(out + "/analysis.csv");
  const CsvRows histogram = read_csv(out + "/entanglement_histogram.csv");
  const std::map<std::string, StapleRows> staples = read_staples(out + "/staples.csv");
  ASSERT_GE(states.rows.size(), 6u);
  ASSERT_EQ(summary.rows.size(), states.rows.size());
  for (std::size_t r = 0; r < summary.rows.size(); ++r) {
    const std::string name = summary.rows[r][summary.column("state")];
    EXPECT_EQ(name + ".state", states.rows[r][states.column("file")]);
    EXPECT_EQ(summary.number(r, "strain"), states.number(r, "strain"));
    const StapleRows& s = staples.at(name);
    ASSERT_EQ(s.T.size(), kStaples);
    const double t_sum = std::accumulate(s.T.begin(), s.T.end(), 0.0);
    EXPECT_EQ(t_sum, 2 * summary.number(r, "entangled_pairs")) << "entanglement is mutual";
    EXPECT_NEAR(summary.number(r, "T_ave"), t_sum / kStaples, 1e-12);
    for (std::size_t t = 0; t < histogram.rows.size(); ++t)
      EXPECT_EQ(histogram.number(t, name), double(std::count(s.T.begin(), s.T.end(), double(t))));
    const double f_ave = summary.number(r, "F_ave_N");
    EXPECT_NEAR(f_ave, std::accumulate(s.F.begin(), s.F.end(), 0.0) / kStaples, 1e-12);
    const auto below = std::count_if(s.F.begin(), s.F.end(), [&](double f) { return f < f_ave; });
    EXPECT_DOUBLE_EQ(summary.number(r, "fraction_below_mean"), double(below) / kStaples);
    EXPECT_DOUBLE_EQ(summary.number(r, "half_force_fraction"), double(carrying(s.F, 0.5)) / kStaples);
    EXPECT_EQ(summary.number(r, "chain_staples"), double(carrying(s.F, 1.0 / 3)));
    std::set<int> chains;
    std::map<std::string, double> classes;
    for (std::size_t i = 0; i < kStaples; ++i) {
      EXPECT_EQ(s.chain[i] >= 0, s.cls[i] != "none") << name << " staple " << i;
      if (s.chain[i] >= 0) chains.insert(s.chain[i]);
      classes[s.cls[i]] += 1;
    }
    EXPECT_EQ(summary.number(r, "chains"), double(chains.size()));
    for (const char* c : {"born", "persistent", "dying", "transient"}) EXPECT_EQ(summary.number(r, c), classes[c]) << c;
    EXPECT_EQ(summary.number(r, "chain_staples"), kStaples - classes["none"]);
  }
}

// A chain staple is born when it was none at the state before, dying when it is none at the
// state after; the first state has no state before and the last none after.
TEST(Analyze, ChainClassesFollowTheNeighbouringStates) {
  const CsvRows summary = read_csv(full_analysis() + "/analysis.csv");
  const std::map<std::string, StapleRows> staples = read_staples(full_analysis() + "/staples.csv");
  std::vector<const StapleRows*> series;
  for (const std::vector<std::string>& row : summary.rows) series.push_back(&staples.at(row[summary.column("state")]));
  const std::size_t n = series.size();
  for (std::size_t k = 0; k < n; ++k)
    for (std::size_t i = 0; i < kStaples; ++i) {
      if (series[k]->chain[i] < 0) continue;
      const bool before = k == 0 || series[k - 1]->chain[i] >= 0, after = k + 1 == n || series[k + 1]->chain[i] >= 0;
      const std::string expected = before ? (after ? "persistent" : "dying") : (after ? "born" : "transient");
      EXPECT_EQ(series[k]->cls[i], expected) << "state " << k << " staple " << i;
    }
}

TEST(Analyze, BurrFitAndCdfTablesAgree) {
  const CsvRows summary = read_csv(full_analysis() + "/analysis.csv");
  int fitted = 0;
  for (std::size_t r = 0; r < summary.rows.size(); ++r) {
    if (summary.number(r, "burr_converged") != 1) continue;
    ++fitted;
    const std::string name = summary.rows[r][summary.column("state")];
    const CsvRows cdf = read_csv(full_analysis() + "/force_cdf_" + name + ".csv");
    ASSERT_EQ(double(cdf.rows.size()), summary.number(r, "burr_samples"));
    const double alpha = summary.number(r, "burr_alpha"), c = summary.number(r, "burr_c"),
                 k = summary.number(r, "burr_k");
    double squares = 0;
    for (std::size_t i = 0; i < cdf.rows.size(); ++i) {
      // P = 1 - (1 + (x/alpha)^c)^(-k), in a form exact also for a tiny (x/alpha)^c and large k.
      const double x = cdf.number(i, "F_over_F_ave"), p = -std::expm1(-k * std::log1p(std::pow(x / alpha, c)));
      EXPECT_NEAR(cdf.number(i, "burr_cdf"), p, 1e-12);
      EXPECT_NEAR(cdf.number(i, "empirical_cdf"), (i + 0.5) / cdf.rows.size(), 1e-15);
      squares += std::pow(p - cdf.number(i, "empirical_cdf"), 2);
    }
    EXPECT_NEAR(summary.number(r, "burr_rms"), std::sqrt(squares / cdf.rows.size()), 1e-9);
  }
  EXPECT_GE(fitted, 1) << "no state had a Burr fit";
}

// Every sphere of a snapshot carries its staple's T and chain class (ParaView colours by them).
TEST(Analyze, SnapshotsCarryEachStaplesEntanglementAndClass) {
  const CsvRows summary = read_csv(full_analysis() + "/analysis.csv");
  const std::map<std::string, StapleRows> staples = read_staples(full_analysis() + "/staples.csv");
  const std::string pvd = read_text(full_analysis() + "/analysis.pvd");
  const std::map<std::string, double> code = {{"none", 0}, {"born", 1}, {"persistent", 2}, {"dying", 3}, {"transient", 4}};
  for (std::size_t r = 0; r < summary.rows.size(); ++r) {
    char file[48];
    std::snprintf(file, sizeof file, "analysis_%06zu.vtp", r);
    EXPECT_NE(pvd.find(file), std::string::npos) << file;
    const std::string xml = read_text(full_analysis() + "/" + file);
    const StapleRows& s = staples.at(summary.rows[r][summary.column("state")]);
    const std::vector<double> particle = point_field(xml, "particle_id"), t = point_field(xml, "T"),
                              cls = point_field(xml, "chain_class");
    ASSERT_EQ(t.size(), particle.size());
    ASSERT_EQ(cls.size(), particle.size());
    for (std::size_t i = 0; i < particle.size(); ++i) {
      const std::size_t p = static_cast<std::size_t>(particle[i]);
      ASSERT_LT(p, kStaples);
      EXPECT_EQ(t[i], s.T[p]);
      EXPECT_EQ(cls[i], code.at(s.cls[p]));
    }
  }
}

// --at takes the state nearest each strain, the later one on a tie (at 0: the clawed pile, not
// the poured one); a state's own figures do not depend on which others are analysed.
TEST(Analyze, AtPicksTheNearestStates) {
  const std::string out = analysed("at", {"--at", "0.12,0"});
  const CsvRows states = read_csv(bundle_run() + "/bundle_states.csv");
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < states.rows.size(); ++k)
    if (std::abs(states.number(k, "strain") - 0.12) <= std::abs(states.number(nearest, "strain") - 0.12)) nearest = k;
  const CsvRows summary = read_csv(out + "/analysis.csv"), full = read_csv(full_analysis() + "/analysis.csv");
  ASSERT_EQ(summary.rows.size(), 2u);
  EXPECT_EQ(summary.rows[0][0], "clawed");
  EXPECT_EQ(summary.rows[1][0] + ".state", states.rows[nearest][states.column("file")]);
  for (std::size_t r = 0; r < 2; ++r) {
    std::size_t same = 0;
    while (same < full.rows.size() && full.rows[same][0] != summary.rows[r][0]) ++same;
    ASSERT_LT(same, full.rows.size());
    for (const char* figure : {"T_ave", "F_ave_N", "half_force_fraction", "chain_staples", "chains"})
      EXPECT_EQ(summary.number(r, figure), full.number(same, figure)) << figure;
  }
}

/// `tangle analyze ARGS --out OUT` refused with exit code 2 and a message holding `expected`;
/// returns OUT.
std::string expect_refused(std::vector<std::string> args, const std::string& expected) {
  const std::string console = fresh_dir("refused") + ".log", out = fresh_dir("refused_out");
  args.insert(args.begin(), "analyze");
  args.insert(args.end(), {"--out", out});
  EXPECT_EQ(tangle_command(args, console), 2) << read_text(console);
  EXPECT_NE(read_text(console).find(expected), std::string::npos) << read_text(console);
  return out;
}

TEST(Analyze, BadInputIsRefusedNamingWhatIsWrong) {
  const std::string empty = fresh_dir("empty");
  fs::create_directories(empty);
  expect_refused({empty}, empty + ": holds no run (no scene.resolved.toml)");
  const std::string scene_only = fresh_dir("scene_only");
  fs::create_directories(scene_only);
  fs::copy(bundle_run() + "/scene.resolved.toml", scene_only);
  expect_refused({scene_only}, "holds no states (no bundle_states.csv)");
  const std::string pair = fresh_dir("pair");
  fs::create_directories(pair);
  { std::ofstream(pair + "/scene.resolved.toml") << default_scene_text(); }
  expect_refused({pair}, "the [pair_test] protocol saves no states");
  const std::string out = expect_refused({bundle_run(), "--at", "0.1,7"}, "--at 7: outside the run, whose states span strains 0 to ");
  EXPECT_FALSE(fs::exists(out)) << "refused before anything is written";
  expect_refused({bundle_run(), "--at", "-0.1"}, "--at -0.1: outside the run");
  // A state of another pile: the scene builds 11 staples, the states hold 12.
  const std::string other = fresh_dir("other_pile");
  fs::copy(bundle_run(), other, fs::copy_options::recursive);
  std::string scene = read_text(other + "/scene.resolved.toml");
  ASSERT_NE(scene.find("count = 12"), std::string::npos);
  scene.replace(scene.find("count = 12"), 10, "count = 11");
  { std::ofstream(other + "/scene.resolved.toml") << scene; }
  expect_refused({other}, "poured.state: written for another system");
}

// A sweep folder: each case that ran analysed into its own folder, and T_ave of each case at
// each strain against each parameter; a failed case and a strain beyond a case's states leave
// empty cells.
TEST(Analyze, SweepGathersEachCaseAgainstItsParameters) {
  const std::string sweep = fresh_dir("sweep"), out = sweep + "/analysis";
  for (const char* c : {"case_0", "case_1"}) {
    fs::create_directories(sweep + "/" + c);
    for (const fs::directory_entry& e : fs::directory_iterator(bundle_run()))
      if (e.is_regular_file()) fs::copy(e.path(), sweep + "/" + c);
  }
  {
    std::ofstream summary(sweep + "/sweep_summary.csv");
    summary << "theta,seed,status,folder,reason\n60,3,ok,elsewhere/case_0,\n75,3,ok,elsewhere/case_1,\n"
            << "90,3,failed,elsewhere/case_2,contact overlap\n";
  }
  ASSERT_EQ(tangle_command({"analyze", sweep, "--at", "0,5"}, sweep + ".log"), 0) << read_text(sweep + ".log");
  EXPECT_TRUE(fs::exists(out + "/case_0/analysis.csv"));
  EXPECT_TRUE(fs::exists(out + "/case_1/analysis.csv"));
  const CsvRows full = read_csv(full_analysis() + "/analysis.csv");
  std::size_t clawed = 0;
  while (full.rows[clawed][0] != "clawed") ++clawed;
  const CsvRows theta = read_csv(out + "/analysis_over_theta.csv");
  ASSERT_EQ(theta.rows.size(), 3u);
  EXPECT_EQ(theta.columns[0], "theta");
  EXPECT_EQ(theta.columns[1], "seed");
  for (std::size_t r = 0; r < 2; ++r) {
    EXPECT_EQ(theta.number(r, "T_ave at 0"), full.number(clawed, "T_ave"));
    EXPECT_EQ(theta.number(r, "chains at 0"), full.number(clawed, "chains"));
  }
  EXPECT_TRUE(std::isnan(theta.number(2, "T_ave at 0"))) << "the failed case has no figures";
  for (std::size_t r = 0; r < 3; ++r) EXPECT_TRUE(std::isnan(theta.number(r, "T_ave at 5")));
  EXPECT_EQ(read_csv(out + "/analysis_over_seed.csv").columns[0], "seed");
}

}  // namespace
}  // namespace tangle
